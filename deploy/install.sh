#!/usr/bin/env bash
# Installs gyrocompd (and gyrocomp-sim, and the gyrocomp CLI where built) with
# its systemd unit and a config. Build first: deploy/setup.sh (or
# `cmake --build build --target gyrocompd gyrocomp-sim`).
#
# Usage: deploy/install.sh [--prefix DIR] [--build-dir DIR] [--no-system]
#   --prefix DIR     install under DIR as if it were / (DIR/usr/local/bin,
#                    DIR/etc/gyrocomp, DIR/etc/systemd/system); default /
#   --build-dir DIR  where the built binaries are; default <repo>/build
#   --no-system      skip everything outside the files: no `gyrocomp` user,
#                    no chown, no systemctl (for a trial, or a package build)
#
# Idempotent: binaries, the unit and the example config are replaced on every
# run; /etc/gyrocomp/gyrocompd.json is written only when there is none, so a
# user's config is never overwritten. Nothing is started or restarted.
set -euo pipefail

repo="$(cd "$(dirname "$0")/.." && pwd)"
prefix="/"
build_dir="$repo/build"
system=1

usage() { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; }

while (($#)); do
  case "$1" in
    --prefix) [ $# -ge 2 ] || { echo "install: --prefix needs a folder" >&2; exit 64; }
              prefix="$2"; shift 2 ;;
    --prefix=*) prefix="${1#*=}"; shift ;;
    --build-dir) [ $# -ge 2 ] || { echo "install: --build-dir needs a folder" >&2; exit 64; }
                 build_dir="$2"; shift 2 ;;
    --build-dir=*) build_dir="${1#*=}"; shift ;;
    --no-system) system=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "install: unknown argument '$1'" >&2; usage >&2; exit 64 ;;
  esac
done

prefix="${prefix%/}"            # "/" -> "", "/tmp/x/" -> "/tmp/x"
bindir="$prefix/usr/local/bin"
docdir="$prefix/usr/local/share/doc/gyrocomp"
confdir="$prefix/etc/gyrocomp"
unitdir="$prefix/etc/systemd/system"
user="gyrocomp"

if ((system)) && [ "$(id -u)" -ne 0 ]; then
  echo "install: run as root (sudo), or pass --no-system (with --prefix) for a trial" >&2
  exit 1
fi

daemon_bin="$build_dir/server/daemon/gyrocompd"
if [ ! -x "$daemon_bin" ]; then
  echo "install: $daemon_bin is missing; build it first:" >&2
  echo "  cmake --build $build_dir -j2 --target gyrocompd gyrocomp-sim" >&2
  exit 1
fi

# Copy next to the target and rename over it: atomic, and safe while the
# old binary is running (the running process keeps the old inode).
install_file() {  # mode source destination
  local mode="$1" src="$2" dst="$3"
  [ -d "$(dirname "$dst")" ] || install -d -m 0755 "$(dirname "$dst")"
  install -m "$mode" "$src" "$dst.new.$$"
  mv -f "$dst.new.$$" "$dst"
  echo "install: $dst"
}

install_file 0755 "$daemon_bin" "$bindir/gyrocompd"
for bin in "$build_dir/server/gyrocomp-sim" "$build_dir/client/cli/gyrocomp"; do
  if [ -x "$bin" ]; then
    install_file 0755 "$bin" "$bindir/$(basename "$bin")"
  else
    echo "install: skipping $(basename "$bin") (not built: $bin)"
  fi
done

# The system user: no login, no home of its own beyond the state folder.
if ((system)); then
  if getent passwd "$user" >/dev/null; then
    echo "install: user $user exists"
  else
    useradd --system --user-group --home-dir /var/lib/gyrocomp --no-create-home \
            --shell /usr/sbin/nologin --comment "gyrocomp job service" "$user"
    echo "install: created system user $user"
  fi
fi

# /etc/gyrocomp: root owns it, the service's group reads it (it may hold a
# TLS key or a token file next to the config).
[ -d "$confdir" ] || install -d -m 0750 "$confdir"
((system)) && chown root:"$user" "$confdir"
install_file 0644 "$repo/deploy/gyrocompd.example.json" "$confdir/gyrocompd.example.json"
if [ -e "$confdir/gyrocompd.json" ]; then
  echo "install: kept the existing $confdir/gyrocompd.json (compare with gyrocompd.example.json)"
else
  install -m 0640 "$repo/deploy/gyrocompd.example.json" "$confdir/gyrocompd.json"
  ((system)) && chown root:"$user" "$confdir/gyrocompd.json"
  echo "install: $confdir/gyrocompd.json (from the example)"
fi

unit_changed=1
if [ -e "$unitdir/gyrocompd.service" ] && cmp -s "$repo/deploy/gyrocompd.service" "$unitdir/gyrocompd.service"; then
  unit_changed=0
fi
install_file 0644 "$repo/deploy/gyrocompd.service" "$unitdir/gyrocompd.service"
install_file 0644 "$repo/docs/daemon.md" "$docdir/daemon.md"

# systemd only when it is the running init (sd_booted(3): /run/systemd/system
# exists) and we installed into the real root.
systemd_running=0
if ((system)) && [ -z "$prefix" ] && [ -d /run/systemd/system ] && command -v systemctl >/dev/null; then
  systemd_running=1
  systemctl daemon-reload
  echo "install: systemctl daemon-reload"
elif ((system)) && [ -z "$prefix" ]; then
  echo "install: systemd is not running here; the unit is installed but not loaded"
fi

echo
echo "Next steps:"
echo "  1. Review $confdir/gyrocompd.json (keys: gyrocompd --help; docs/daemon.md)."
echo "     It listens on 127.0.0.1 only; before listening elsewhere set tls-cert/tls-key"
echo "     and token-file (files in $confdir, owner root, group $user, mode 0640)."
if ((systemd_running)); then
  if systemctl is-active --quiet gyrocompd; then
    echo "  2. Restart to run the new binary: sudo systemctl restart gyrocompd"
    ((unit_changed)) && echo "     (the unit changed too; daemon-reload has been run)"
  else
    echo "  2. Start it now and at boot: sudo systemctl enable --now gyrocompd"
  fi
  echo "  3. Follow the log: journalctl -u gyrocompd -f"
else
  echo "  2. On a systemd host: sudo systemctl daemon-reload && sudo systemctl enable --now gyrocompd"
  echo "     Without systemd: sudo -u $user $bindir/gyrocompd --config $confdir/gyrocompd.json"
  echo "     (create /var/lib/gyrocomp owned by $user first; systemd's StateDirectory= does it otherwise)"
  echo "  3. Log: journalctl -u gyrocompd -f (under systemd), else gyrocompd's stderr"
fi
echo "  Health: grpc_health_probe -addr 127.0.0.1:50051, or see docs/daemon.md for a python3-grpcio check"
