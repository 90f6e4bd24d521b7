"""Scene files: YAML read safely with the line of every key, checked against the registered
component and section types (`engine.scene.load`)."""
