"""The ``morphgnn`` command line."""
