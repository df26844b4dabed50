"""Adds this plugin's conf/ (hydra/sweeper/doe.yaml) to every Hydra app's config search path."""

from hydra.core.config_search_path import ConfigSearchPath
from hydra.plugins.search_path_plugin import SearchPathPlugin


class DoeSearchPathPlugin(SearchPathPlugin):
    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        search_path.append(provider="warpdem_doe_sweeper", path="pkg://hydra_plugins.warpdem_doe_sweeper.conf")
