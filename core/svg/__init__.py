"""core/svg"""
