"""Built-in component types of this kind, one file each."""
