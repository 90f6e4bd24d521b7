"""The engine's own features, written as plugins like any user's (Bevy's way)."""
