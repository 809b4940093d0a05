"""The command line: the parser and its commands, the interop commands, the entry that handles Ctrl+C."""
