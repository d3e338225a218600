"""core/surface"""
