"""core/weights"""
