"""pictoon.render"""
