"""pictoon.generator"""
