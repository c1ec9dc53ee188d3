"""End-to-end jobs behind the CLI commands: each turns parameters into files and results."""
