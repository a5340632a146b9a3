"""Sub-commands of the ``panto`` command; each module has ``main(argv) -> int``."""
