"""core/geometry"""
