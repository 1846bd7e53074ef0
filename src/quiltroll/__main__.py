from quiltroll.cli import entry

entry()
