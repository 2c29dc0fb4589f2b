"""pictoon: a personal cartoon avatar, generated from one photo and lip-synced to your voice."""

__version__ = "0.1.0"
