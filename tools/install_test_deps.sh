#!/usr/bin/env bash
# System packages the tests use (headless chromium for the viewer test, LIGGGHTS 3.8 and Open MPI
# for the cross-code check tests/test_liggghts_crosscheck.py). Best effort: a test whose tool is
# missing skips with the reason printed.
set -u
need=()
command -v chromium >/dev/null 2>&1 || need+=(chromium)
command -v liggghts >/dev/null 2>&1 || need+=(liggghts)
command -v mpirun >/dev/null 2>&1 || need+=(openmpi-bin)
if ((${#need[@]})) && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}") >/dev/null 2>&1 \
    || echo "install_test_deps: could not install ${need[*]}; dependent tests will skip"
fi
exit 0
