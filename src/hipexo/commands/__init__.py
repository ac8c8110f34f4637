"""One module per `hipexo` subcommand. Each parses flags, calls the library, reports."""
