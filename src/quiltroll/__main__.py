from quiltroll.cli import entry

if __name__ == "__main__":  # not when a process pool's spawned worker imports the main module
    entry()
