#!/usr/bin/env bash
# Every program the build, the main job and the tests call comes from a
# package that scripts/install_deps.sh installs (one it names or one they
# depend on), or from one that a minimal Debian 12 has (Priority: required). A program missing here, or owned only
# by a package the script does not name, fails with its name.
#   tests/install_deps_test.sh SOURCE_DIR
set -euo pipefail
src=${1:?usage: install_deps_test.sh SOURCE_DIR}
# shellcheck disable=SC1090
source <(sed -n '/^packages=(/,/^)/p' "$src/scripts/install_deps.sh")
# What installing them brings: the packages and everything they depend on.
listed=" $(apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks --no-replaces \
  --no-enhances "${packages[@]}" | grep -v '^ ' | sed 's/:.*//' | sort -u | tr '\n' ' ') "
# program: who calls it
programs=(
  "make:CMake's default generator (scripts/build.sh release)"
  "cmake:scripts/build.sh" "ninja:scripts/build.sh asan" "c++:the release build" "clang++:the sanitizer build"
  "cc:the main job's replay, asmc hil's client, the export tests" "git:scripts/fresh_check.sh, the clone"
  "pgrep:tests/mpi_test.cc" "kill:tests/mpi_test.cc" "script:tests/cli_test.cc (a terminal)"
  "mount:tests/cli_test.cc (a full tmpfs)" "umount:tests/cli_test.cc" "ldd:tests/cli_test.cc"
  "gnuplot:--plot" "chromium:the report test" "mpirun:tests/mpi_test.cc" "python3:tests/python"
  "sed:tests, scripts" "nproc:scripts/test.sh" "dpkg-query:scripts/install_deps.sh"
  "arm-none-eabi-gcc:asmc pil" "arm-none-eabi-size:asmc pil" "qemu-system-arm:asmc pil" "timeout:asmc pil"
)
# Debian's programs, not a user's own in /usr/local or a version manager's shims.
export PATH=/usr/sbin:/usr/bin:/sbin:/bin
failed=0
for row in "${programs[@]}"; do
  prog=${row%%:*} why=${row#*:}
  if ! path=$(command -v "$prog"); then
    echo "install_deps_test: $prog ($why) is not installed" >&2
    failed=1
    continue
  fi
  # The owners along the symlink chain (/usr/bin/cc -> /etc/alternatives/cc -> /usr/bin/gcc ...).
  ok=0 owners=""
  p=$path
  for _ in 1 2 3 4 5 6; do
    # With /usr merged, dpkg may know /usr/bin/mount as /bin/mount.
    for pkg in $( (dpkg-query -S "$p" || dpkg-query -S "${p#/usr}") 2>/dev/null | sed 's/:.*//; s/,//g'); do
      pkg=${pkg%%:*}
      owners+="$pkg "
      if [[ "$listed" == *" $pkg "* ]] ||
        [[ "$(dpkg-query -W -f='${Priority}' "$pkg" 2>/dev/null)" == required ]]; then
        ok=1
      fi
    done
    [[ -L "$p" ]] || break
    t=$(readlink "$p")
    [[ "$t" == /* ]] || t="$(dirname "$p")/$t"
    p=$t
  done
  if [[ $ok -eq 0 ]]; then
    echo "install_deps_test: $prog ($why, $path) comes from '${owners% }', which scripts/install_deps.sh does not bring" >&2
    failed=1
  fi
done
[[ $failed -eq 0 ]] && echo "install_deps_test: all ${#programs[@]} programs come from installed or required packages"
exit $failed
