#!/usr/bin/env bash
# Assemble the build context of deploy/container/Containerfile in CONTEXT (a new or empty
# folder): CONTEXT/root/ holds the spinsat binary at /usr/local/bin/spinsat, the dynamic
# loader and exactly the shared libraries `ldd` lists for the binary (at the paths it
# lists), an /etc/passwd and /etc/group with the user spinsat (uid and gid 65532) and an
# empty /tmp (mode 1777).
#
#   deploy/container/build-context.sh CONTEXT [BINARY]     # BINARY: target/release/spinsat
set -euo pipefail
umask 022
if [ $# -lt 1 ] || [ $# -gt 2 ]; then
    echo "usage: $0 CONTEXT [BINARY]" >&2
    exit 2
fi
CTX=$1
BIN=${2:-$(dirname "$0")/../../target/release/spinsat}
if [ ! -x "$BIN" ]; then
    echo "build-context: no binary at $BIN (cargo build --release --bin spinsat)" >&2
    exit 1
fi
if [ -e "$CTX" ] && [ -n "$(ls -A "$CTX")" ]; then
    echo "build-context: $CTX exists and is not empty" >&2
    exit 1
fi
R=$CTX/root
mkdir -p "$R/usr/local/bin" "$R/etc" "$R/tmp"
chmod 1777 "$R/tmp"
cp "$BIN" "$R/usr/local/bin/spinsat"
chmod 0755 "$R/usr/local/bin/spinsat"

# The loader the binary names (PT_INTERP) and every library ldd resolves, copied with
# symbolic links followed to the path ldd prints. A static binary has neither.
if ldd "$BIN" >/dev/null 2>&1; then
    ldd "$BIN" | while read -r a b c _; do
        case "$a" in
            /*) f=$a ;;                                  # the loader: /lib64/ld-linux-….so.2
            *) if [ "$b" = "=>" ] && [ "${c:0:1}" = / ]; then f=$c; else continue; fi ;;
        esac
        mkdir -p "$R$(dirname "$f")"
        cp -L "$f" "$R$f"
        echo "build-context: $f"
    done
    if ldd "$BIN" | grep -q "not found"; then
        echo "build-context: ldd cannot resolve every library of $BIN" >&2
        exit 1
    fi
fi

cat > "$R/etc/passwd" <<PASSWD
root:x:0:0:root:/root:/sbin/nologin
spinsat:x:65532:65532:spinsat:/tmp:/sbin/nologin
PASSWD
cat > "$R/etc/group" <<GROUP
root:x:0:
spinsat:x:65532:
GROUP
chmod 0644 "$R/etc/passwd" "$R/etc/group"
echo "build-context: $(du -sh "$R" | cut -f1) in $R"
