"""The rich console shared by the commands (stderr stays free for errors)."""

from rich.console import Console

console = Console(highlight=False)
