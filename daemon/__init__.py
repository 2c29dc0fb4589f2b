"""pictoon.daemon"""
