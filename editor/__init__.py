"""pictoon.editor"""
