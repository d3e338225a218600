"""core/skin2d"""
