"""Subcommand modules of the command line; each defines ``register(subparsers)``.

Shared helpers for subcommands live in :mod:`bendmap._cli._common`.
"""
