"""The subcommands of `pictoon`: the only layer that composes the modules."""
