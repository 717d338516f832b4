"""The ``h2loop`` command-line tool."""
