"""``segdmp --help`` lists every command a user can run, nested ones included."""

from __future__ import annotations

import argparse
import re

from segdmp.cli import build_parser


def _runnable_commands(parser: argparse.ArgumentParser, prefix: str = "") -> list[str]:
    """Every command path that ends in a parser without further sub-commands."""
    found = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found += _runnable_commands(sub, f"{prefix}{name} ") or [f"{prefix}{name}"]
    return found


def test_help_lists_every_command_with_its_help(monkeypatch):
    monkeypatch.setenv("COLUMNS", "200")
    parser = build_parser()
    text = parser.format_help()
    commands = _runnable_commands(parser)
    for required in ("dataset describe", "course check", "course execute", "cnn train"):
        assert required in commands
    for command in commands:
        # one line each: the command's words, then its help text
        assert re.search(rf"^ +{re.escape(command)} +\S", text, re.MULTILINE), command
    assert "commands:" in text
