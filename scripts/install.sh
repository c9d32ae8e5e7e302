#!/usr/bin/env bash
# Installs a built `reach` with its man pages and shell completions:
#   scripts/install.sh BINARY DESTDIR PREFIX
# puts BINARY at DESTDIR/PREFIX/bin/reach, the man pages (`reach man`) in
# DESTDIR/PREFIX/share/man/man1/, and the bash, zsh and fish completions
# (`reach completions`) where those shells look under PREFIX. `make install`
# calls it with the release binary, DESTDIR empty and PREFIX /usr/local.
set -euo pipefail
if [ $# -ne 3 ]; then
  echo "usage: $0 BINARY DESTDIR PREFIX" >&2
  exit 2
fi
bin=$1 destdir=$2 prefix=$3
case $prefix in
  /*) ;;
  *) echo "install: PREFIX must be an absolute path, got '$prefix'" >&2; exit 2 ;;
esac
[ -x "$bin" ] || { echo "install: no executable at $bin (build it first: make release)" >&2; exit 2; }
root=$destdir$prefix
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Everything is generated first, so that a failure there installs nothing;
# the binary is installed last, so that a copy that fails part-way (no room,
# no permission) leaves no `reach` whose pages and completions are missing.
"$bin" man --out "$work/man" >/dev/null
"$bin" completions bash > "$work/reach.bash"
"$bin" completions zsh > "$work/_reach"
"$bin" completions fish > "$work/reach.fish"
install -d "$root/bin" "$root/share/man/man1" "$root/share/bash-completion/completions" \
  "$root/share/zsh/site-functions" "$root/share/fish/vendor_completions.d"
install -m 0644 "$work"/man/*.1 "$root/share/man/man1/"
install -m 0644 "$work/reach.bash" "$root/share/bash-completion/completions/reach"
install -m 0644 "$work/_reach" "$root/share/zsh/site-functions/_reach"
install -m 0644 "$work/reach.fish" "$root/share/fish/vendor_completions.d/reach.fish"
install -m 0755 "$bin" "$root/bin/reach"
echo "installed reach into $root/bin (man pages in $root/share/man/man1, completions for bash, zsh and fish)"
