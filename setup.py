"""Build hook: a wheel carries the top-level `conf/` (the configs' one source) as the package
data `warpdem/conf/`, where warpdem.paths.conf_dir() finds it in an installed wheel.
Everything else about the package is in pyproject.toml."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

CONF = Path(__file__).resolve().parent / "conf"


class build_py_with_conf(build_py):
    """build_py, plus conf/**/*.yaml copied to <build>/warpdem/conf/."""

    def _conf_targets(self):
        target = Path(self.build_lib) / "warpdem" / "conf"
        return [(src, target / src.relative_to(CONF)) for src in sorted(CONF.rglob("*.yaml"))]

    def run(self):
        super().run()
        # an editable install reads conf/ in place, so an edited config needs no reinstall
        if getattr(self, "editable_mode", False):
            return
        if not (CONF / "config.yaml").is_file():
            raise SystemExit(f"{CONF / 'config.yaml'} is missing: the wheel would not run")
        # a build/ folder reused from an earlier build may hold configs since removed from conf/
        shutil.rmtree(Path(self.build_lib) / "warpdem" / "conf", ignore_errors=True)
        for src, dst in self._conf_targets():
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)

    def get_outputs(self, include_bytecode=1):
        outputs = super().get_outputs(include_bytecode)
        if getattr(self, "editable_mode", False):
            return outputs
        return outputs + [str(dst) for _, dst in self._conf_targets()]


setup(cmdclass={"build_py": build_py_with_conf})
