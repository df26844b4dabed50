"""warpdem.paths.conf_dir(): a checkout's conf/ first, then a wheel's packaged copy, else a clear error."""

from __future__ import annotations

from pathlib import Path

import pytest

import warpdem.paths as paths

ROOT = Path(__file__).resolve().parent.parent


def _tree(root: Path, files):
    for f in files:
        (root / f).parent.mkdir(parents=True, exist_ok=True)
        (root / f).write_text("")
    return root


def test_this_checkout_reads_its_top_level_conf():
    assert paths.conf_dir() == ROOT / "conf"


def test_checkout_conf_wins_over_a_packaged_copy(tmp_path, monkeypatch):
    _tree(tmp_path, ["pyproject.toml", "conf/config.yaml", "warpdem/conf/config.yaml"])
    monkeypatch.setattr(paths, "_PACKAGE", tmp_path / "warpdem")
    assert paths.conf_dir() == tmp_path / "conf"


def test_site_packages_uses_the_packaged_copy(tmp_path, monkeypatch):
    # a stray conf/ next to the package in site-packages is not warpdem's: no pyproject.toml there
    _tree(tmp_path, ["conf/config.yaml", "warpdem/conf/config.yaml"])
    monkeypatch.setattr(paths, "_PACKAGE", tmp_path / "warpdem")
    assert paths.conf_dir() == tmp_path / "warpdem" / "conf"


def test_no_configs_anywhere_names_both_places(tmp_path, monkeypatch):
    _tree(tmp_path, ["pyproject.toml", "warpdem/__init__.py"])
    monkeypatch.setattr(paths, "_PACKAGE", tmp_path / "warpdem")
    with pytest.raises(FileNotFoundError) as e:
        paths.conf_dir()
    assert str(tmp_path / "conf") in str(e.value) and str(tmp_path / "warpdem" / "conf") in str(e.value)
