# in_0700.sh TEST GRAINPRESS SOURCE_DIR: run the end-to-end test TEST.sh
# (one whose cases run as another user) as from a clone under a folder only
# root may enter, as a build in root's home or in `mktemp -d` is: the
# binary copied to <tmp>/g/build/, the test's scratch directory under it,
# <tmp> itself 0700.  The test passes only if what the other user must
# reach (the binary, the databases) was put where that user can reach it.
# Not root: nothing runs as another user, so SKIPPED (exit 77).
set -u
name=$1 bin=$2 src=$3
if [ "$(id -u)" != 0 ]; then
  printf 'SKIPPED: not root: no case of %s runs as another user\n' "$name"
  exit 77
fi
top=$(mktemp -d) || exit 1
trap 'rm -rf "$top"' EXIT
chmod 0700 "$top"
mkdir -p "$top/g/build" && cp "$bin" "$top/g/build/grainpress" || exit 1
printf 'note: %s from %s (mode %s)\n' "$name" "$top/g/build" "$(stat -c %a "$top")"
cd "$top/g/build" && bash "$src/tests/runner/$name.sh" "$top/g/build/grainpress" "$src"
