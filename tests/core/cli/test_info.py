"""`splineskin info`: through core.cli.main when the whole CLI is importable, and through
core.cli_svg directly (it must work on its own)."""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from splineskin.core.cli import info as cli_svg
from tests.conftest import PAPER_DIR, SAMPLE_DIR

HERE = Path(__file__).resolve().parent
SHELL = SAMPLE_DIR / "shell.svg"
CLAM = PAPER_DIR / "clam-songrun" / "clam-songrun.svg"


def run_direct(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="splineskin")
    cli_svg.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    return args.func(args)


def test_info_json_direct(capsys):
    assert run_direct(["info", str(SHELL), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["splines"] == info["closed"] + info["open"] == 10
    assert info["curves"] == 53 and info["closed"] == 1
    assert info["segments"]["cubic"] == 53 and info["segments"]["line"] == 0
    assert info["bbox"] == [9.153, 100.091, 390.847, 368.8]
    assert info["warnings"] == []


def test_info_text_direct(capsys):
    assert run_direct(["info", str(SHELL)]) == 0
    out = capsys.readouterr().out
    assert "splines:   10 (1 closed, 9 open)" in out
    assert "curves:    53 cubic" in out
    assert "bbox:      [9.153, 100.091, 390.847, 368.8] (user units)" in out


def test_clam_has_56_curves(capsys):
    if not CLAM.is_file():
        pytest.skip(f"the paper's clam is absent ({CLAM})")
    assert run_direct(["info", str(CLAM), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["curves"] == 56
    assert info["splines"] == 6 and info["closed"] == 6


def test_info_reports_warnings(tmp_path, capsys):
    f = tmp_path / "use.svg"
    f.write_text('<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">'
                 '<path id="p" d="M0 0 L1 1"/><use xlink:href="#p" x="5"/>'
                 '<use xlink:href="#missing"/></svg>')
    run_direct(["info", str(f), "--json"])
    info = json.loads(capsys.readouterr().out)
    assert len(info["warnings"]) == 1 and "<use>" in info["warnings"][0]
    assert info["companions"] == {"clone": 1} and info["splines"] == 1


def test_info_through_main(capsys):
    from splineskin.core.cli.main import main

    assert main(["info", str(SHELL), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert {"splines", "curves", "bbox", "closed", "open", "segments", "warnings"} <= set(info)
    assert info["curves"] == 53


@pytest.mark.parametrize("content, message", [
    (None, "no such file"),
    ("not xml at all", "not a well-formed XML file"),
    ("<html/>", "not an SVG document"),
    ('<svg xmlns="http://www.w3.org/2000/svg"><text>hi</text></svg>', "no paths to deform"),
    ('<svg xmlns="http://www.w3.org/2000/svg"><path id="bad" d="M0 0 L 1 x"/></svg>',
     "'bad'"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, content, message):
    from splineskin.core.cli.main import main

    f = tmp_path / "in.svg"
    if content is not None:
        f.write_text(content)
    assert main(["info", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("splineskin: error: ") and message in err
    assert err.count("\n") == 1 and "Traceback" not in err
