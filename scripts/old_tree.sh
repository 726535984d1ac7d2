# Sourced by the scripts that compare an earlier revision with the work tree
# (bench_compare.sh, startup.sh):
#   old_tree_build SCRIPT REV TARGET FILE
# checks that REV is a revision of this repository, builds the work tree
# (scripts/build.sh release) and REV's TARGET in a git worktree under
# ${TMPDIR:-/tmp} unless FILE (relative to its build folder) is already
# there, and sets sha (REV's commit) and old_tree (the worktree).
old_tree_build() {
  local script=$1 rev=$2 target=$3 file=$4
  if ! sha=$(git rev-parse --verify --quiet "$rev^{commit}"); then
    echo "$script: '$rev' is not a revision of this repository" >&2
    exit 2
  fi
  scripts/install_deps.sh
  scripts/build.sh release
  old_tree=${TMPDIR:-/tmp}/asmc-bench-${sha:0:12}
  if [[ ! -x "$old_tree/build/$file" ]]; then
    rm -rf "$old_tree"
    git worktree prune
    git worktree add --detach -f "$old_tree" "$sha" >/dev/null
    cmake -S "$old_tree" -B "$old_tree/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build "$old_tree/build" --target "$target"
  fi
}
