"""The model commands of the CLI (inspect, pose, convert, view), one module each."""
