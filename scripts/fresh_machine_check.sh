#!/usr/bin/env bash
# Developer tool: checks the README's quick start on a fresh Debian 12 machine, in a clean
# Debian 12 root made with debootstrap (this machine has the project's packages installed, so it
# cannot show what a fresh one does).
#   scripts/fresh_machine_check.sh [--root DIR] [--keep] [--] [COMMAND...]
# Default DIR /var/tmp/lpv-fresh-root. Each COMMAND is one shell command line run in the clone;
# the default ones are `scripts/reproduce.sh --ros` twice, then `scripts/test.sh` twice (the
# second run of each shows that the rebuild is incremental). Prints each command's exit code and
# wall time; exits 1 if any failed (2 on a usage or setup error).
#
# As root only (it debootstraps, mounts and chroots). It installs debootstrap on this machine with
# apt-get when it is missing (a developer tool, not a project dependency: setup.sh does not
# install it). What it does:
# - the base: `debootstrap --variant=minbase bookworm DIR http://deb.debian.org/debian`, the
#   bookworm, bookworm-updates and bookworm-security suites in its /etc/apt/sources.list (as on a
#   normal Debian 12 machine), then only what a user needs to get the repository: git and
#   ca-certificates (--no-install-recommends). None of the project's dependencies: installing them
#   is what the check checks. DIR/.lpv-fresh-base-complete marks a finished base, and a snapshot of
#   it is kept in DIR.base.tar; a DIR without both is made again from scratch.
# - for the run: /etc/resolv.conf, /etc/hosts and the CA certificates of
#   /usr/local/share/ca-certificates copied in (the chroot shares this machine's network, host name
#   and any TLS-intercepting egress proxy that this machine trusts: without its CA, pip fails);
#   /proc, /sys, /dev, /dev/pts bind-mounted and a tmpfs on /dev/shm, unmounted on exit (also on
#   an error or SIGINT), after ending any process left in the chroot.
# - a clone of this repository's committed HEAD (`git clone --no-local`, like CI's clean clone:
#   uncommitted changes are not part of the check) in DIR/work/lpv_tracker, always a new one.
# - each COMMAND as `chroot DIR /bin/bash -lc 'cd /work/lpv_tracker && COMMAND'` with a clean
#   environment (env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
#   TERM=dumb LANG=C.UTF-8) and no standard input: nothing of this machine's pyenv, venv or build
#   directories is visible in it. A process a command leaves running in the chroot is named and
#   ended before the next command.
# - logs: DIR/../lpv-fresh-logs/0-base.log (debootstrap and git) and <n>-<name>.log per command
#   (outside the chroot); the last 40 lines of a failing command's log are printed.
# - at the end, without --keep, the clone is removed and the base is restored from its snapshot
#   (so the next check again starts on a machine without the project's packages, from a new clone,
#   without debootstrapping again). --keep leaves the clone and the chroot as they are, for
#   inspection (`chroot DIR /bin/bash`); the next run then reuses that chroot with what was
#   installed in it (it names the packages beyond the base): a way to continue after working
#   around a problem by hand inside the chroot. A workaround inside the clone has to be part of the
#   command instead, e.g. -- 'sed -i ... scripts/setup.sh && scripts/reproduce.sh --ros'.
# Time, measured on 2 cores: the base 1 min; reproduce.sh --ros 15 min (it installs and builds
# everything), again 4 min; then test.sh 27.5 min (two more builds), again 10 min; restoring the
# base a few minutes (removing the build trees). Run nothing else heavy meanwhile.
set -euo pipefail

usage() { sed -n '5,6p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,3\}//' >&2; exit 2; }
die() { echo "fresh_machine_check: $*" >&2; exit 2; }

root_dir=/var/tmp/lpv-fresh-root
keep=0
commands=()
while [ $# -gt 0 ]; do
  case $1 in
    --root) [ $# -ge 2 ] || usage; root_dir=$2; shift 2 ;;
    --root=*) root_dir=${1#--root=}; shift ;;
    --keep) keep=1; shift ;;
    -h | --help) usage ;;
    --) shift; commands+=("$@"); break ;;
    -*) echo "fresh_machine_check: unknown option $1" >&2; usage ;;
    *) commands+=("$@"); break ;;
  esac
done
[ ${#commands[@]} -gt 0 ] || commands=("scripts/reproduce.sh --ros" "scripts/reproduce.sh --ros"
  "scripts/test.sh" "scripts/test.sh")

[ "$(id -u)" -eq 0 ] || die "must run as root (it runs debootstrap, mount and chroot); try: sudo $0 $*"

repo=$(git -C "$(dirname "${BASH_SOURCE[0]}")/.." rev-parse --show-toplevel)
root_dir=$(realpath -m "$root_dir")
# Guard the rm -rf below: DIR must be a dedicated directory, at least two levels deep.
case $root_dir in
  / | /bin | /boot | /dev | /etc | /home | /lib* | /opt | /proc | /root | /run | /sbin | /srv | /sys | \
    /tmp | /usr | /var | /var/tmp | /work | "$repo" | "$repo"/*)
    die "refusing --root $root_dir: use a dedicated directory such as /var/tmp/lpv-fresh-root" ;;
esac
[ "$(dirname "$root_dir")" != / ] || die "refusing --root $root_dir: not at least two levels deep"
parent=$(dirname "$root_dir")
log_dir=$parent/lpv-fresh-logs
snapshot=$root_dir.base.tar
base_stamp=$root_dir/.lpv-fresh-base-complete
base_packages=$root_dir/.lpv-fresh-base-packages
owner_mark=$root_dir/.lpv-fresh-root
clone=$root_dir/work/lpv_tracker
mkdir -p "$parent" "$log_dir"
rm -f "$log_dir"/[0-9]*-*.log

clean_env=(env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
  TERM=dumb LANG=C.UTF-8)
in_root() { "${clean_env[@]}" /usr/sbin/chroot "$root_dir" "$@" </dev/null; }

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { s = b - a; printf "%dm%02ds (%.0f s)", s / 60, s % 60, s }'; }

# Mount points below DIR, deepest first.
mounts_below() {
  awk -v r="$root_dir/" 'index($5, r) == 1 { print $5 }' /proc/self/mountinfo | sort -r
}
# Processes whose root directory is the chroot (only ones this script started there).
chroot_pids() {
  local p pid
  for p in /proc/[0-9]*; do
    pid=${p#/proc/}
    [ "$pid" != $$ ] || continue
    [ "$(readlink "$p/root" 2>/dev/null)" = "$root_dir" ] && echo "$pid"
  done
  return 0
}
# Ends what a command left running in the chroot, naming it; returns 1 if there was any.
end_chroot_processes() {
  local pids pid
  mapfile -t pids < <(chroot_pids)
  [ ${#pids[@]} -gt 0 ] || return 0
  echo "== ${#pids[@]} process(es) left running in the chroot, ending them:"
  for pid in "${pids[@]}"; do
    echo "   $pid: $(tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null | cut -c1-160)"
  done
  kill -TERM "${pids[@]}" 2>/dev/null || true
  for _ in 1 2 3 4 5; do
    mapfile -t pids < <(chroot_pids)
    [ ${#pids[@]} -gt 0 ] || return 1
    sleep 1
  done
  kill -KILL "${pids[@]}" 2>/dev/null || true
  return 1
}
unmount_all() {
  local m
  for m in $(mounts_below); do
    umount "$m" 2>/dev/null || umount -l "$m" || echo "fresh_machine_check: could not unmount $m" >&2
  done
}
mount_all() {
  local d
  cp -L /etc/resolv.conf "$root_dir/etc/resolv.conf.new" && mv -f "$root_dir/etc/resolv.conf.new" \
    "$root_dir/etc/resolv.conf"
  cp -L /etc/hosts "$root_dir/etc/hosts"
  for d in proc sys dev dev/pts; do
    mkdir -p "$root_dir/$d"
    mountpoint -q "$root_dir/$d" && continue
    mount --bind "/$d" "$root_dir/$d"
    mount --make-private "$root_dir/$d"  # no mount or unmount below it reaches this machine's
  done
  mkdir -p "$root_dir/dev/shm"
  mountpoint -q "$root_dir/dev/shm" ||
    mount -t tmpfs -o mode=1777,nosuid,nodev tmpfs "$root_dir/dev/shm"
}
# Removes DIR: only with nothing mounted below it, and never crossing into another file system.
remove_root() {
  end_chroot_processes >/dev/null || true
  unmount_all
  [ -z "$(mounts_below)" ] || die "still mounted below $root_dir: $(mounts_below | tr '\n' ' ')"
  rm -rf --one-file-system "$root_dir"
}
installed_packages() { in_root dpkg-query -W -f '${Package}\n' | sort; }

on_exit() {
  local rc=$?
  trap - EXIT INT TERM
  end_chroot_processes >/dev/null || true
  unmount_all
  if [ "$keep" = 1 ]; then
    [ ! -d "$clone" ] || echo "== kept: the clone $clone and the chroot (chroot $root_dir /bin/bash)"
  elif [ -f "$base_stamp" ] && [ -f "$snapshot" ]; then
    echo "== restoring the pristine base from $snapshot (the clone is removed)"
    remove_root && mkdir -p "$root_dir" && tar -C "$root_dir" --numeric-owner -xpf "$snapshot" &&
      date -u +%FT%TZ >"$base_stamp" || echo "fresh_machine_check: restoring the base failed" >&2
  elif [ -d "$clone" ]; then
    rm -rf --one-file-system "$clone"
  fi
  exit "$rc"
}
trap on_exit EXIT
trap 'echo "fresh_machine_check: interrupted" >&2; exit 130' INT
trap 'echo "fresh_machine_check: terminated" >&2; exit 143' TERM

# --- the base ---------------------------------------------------------------------------------
base_log=$log_dir/0-base.log
if [ -f "$base_stamp" ] && [ -f "$snapshot" ]; then
  echo "== reusing the base $root_dir (made $(cat "$base_stamp"))"
else
  if ! command -v debootstrap >/dev/null; then
    echo "== installing debootstrap on this machine (developer tool)"
    apt-get update -q >"$base_log" 2>&1 &&
      DEBIAN_FRONTEND=noninteractive apt-get install -y -q debootstrap >>"$base_log" 2>&1 ||
      { tail -n 40 "$base_log"; die "could not install debootstrap"; }
  fi
  if [ -e "$root_dir" ]; then
    if [ -n "$(ls -A "$root_dir")" ] && [ ! -e "$owner_mark" ]; then
      die "$root_dir exists, is not empty and was not made by this script: refusing to delete it"
    fi
    echo "== $root_dir is not a complete base: starting over"
    remove_root
  fi
  rm -f "$snapshot"
  mkdir -p "$root_dir"
  touch "$owner_mark"
  base_start=$(now)
  echo "== debootstrap --variant=minbase bookworm $root_dir (log: $base_log)"
  debootstrap --variant=minbase bookworm "$root_dir" http://deb.debian.org/debian >>"$base_log" 2>&1 ||
    { tail -n 40 "$base_log"; die "debootstrap failed"; }
  cat >"$root_dir/etc/apt/sources.list" <<'EOF'
deb http://deb.debian.org/debian bookworm main
deb http://deb.debian.org/debian bookworm-updates main
deb http://deb.debian.org/debian-security bookworm-security main
EOF
  # A chroot has no init: packages must not try to start services.
  printf '#!/bin/sh\nexit 101\n' >"$root_dir/usr/sbin/policy-rc.d"
  chmod 755 "$root_dir/usr/sbin/policy-rc.d"
  mount_all
  echo "== installing git ca-certificates in the base"
  { in_root apt-get update -q &&
    in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      git ca-certificates &&
    in_root apt-get clean; } >>"$base_log" 2>&1 || { tail -n 40 "$base_log"; die "installing git failed"; }
  installed_packages >"$base_packages"
  unmount_all
  tar -C "$root_dir" --numeric-owner -cpf "$snapshot.partial" . && mv "$snapshot.partial" "$snapshot"
  date -u +%FT%TZ >"$base_stamp"
  base_end=$(now)
  echo "== base ready: debootstrap + git ca-certificates took $(elapsed "$base_start" "$base_end")" |
    tee -a "$base_log"
fi

mount_all
# This machine's own CA certificates (those of a TLS-intercepting egress proxy, say) are part of
# its network, like resolv.conf: without them HTTPS (pip's downloads) fails in the chroot.
if [ -n "$(ls -A /usr/local/share/ca-certificates 2>/dev/null)" ]; then
  mkdir -p "$root_dir/usr/local/share/ca-certificates"
  cp -rL /usr/local/share/ca-certificates/. "$root_dir/usr/local/share/ca-certificates/"
  in_root update-ca-certificates >/dev/null 2>&1 || die "update-ca-certificates failed in the chroot"
fi
mapfile -t extra < <(comm -13 "$base_packages" <(installed_packages))
if [ ${#extra[@]} -gt 0 ]; then
  echo "== NOTE: not a fresh machine: ${#extra[@]} packages beyond the base are installed in the" \
    "chroot (left by a --keep run or by hand): ${extra[*]:0:12}$([ ${#extra[@]} -le 12 ] || echo ' ...')"
fi

# --- the clone --------------------------------------------------------------------------------
sha=$(git -C "$repo" rev-parse HEAD)
branch=$(git -C "$repo" symbolic-ref -q --short HEAD || echo lpv-fresh-check)
dirty=$(git -C "$repo" status --porcelain --untracked-files=no | wc -l)
rm -rf --one-file-system "$clone"
mkdir -p "$(dirname "$clone")"
echo "== cloning $repo at $sha ($branch) into $clone"
[ "$dirty" = 0 ] || echo "   ($dirty uncommitted changes in $repo are not part of the check)"
git clone -q --no-local --no-checkout "$repo" "$clone"
git -C "$clone" cat-file -e "$sha^{commit}" 2>/dev/null || git -C "$clone" fetch -q origin HEAD
git -C "$clone" checkout -q -B "$branch" "$sha"

# --- the commands -----------------------------------------------------------------------------
codes=()
times=()
failed=0
n=0
for cmd in "${commands[@]}"; do
  n=$((n + 1))
  name=$(printf '%s' "$cmd" | sed -e 's#^scripts/##' -e 's/[^A-Za-z0-9._-]\{1,\}/_/g' | cut -c1-60)
  log=$log_dir/$n-$name.log
  echo "== [$n/${#commands[@]}] $cmd (log: $log)"
  {
    echo "== $cmd"
    echo "== in chroot $root_dir, /work/lpv_tracker at $sha, started $(date -u +%FT%TZ)"
  } >"$log"
  start=$(now)
  set +e
  in_root /bin/bash -lc "cd /work/lpv_tracker && $cmd" >>"$log" 2>&1
  rc=$?
  set -e
  end=$(now)
  echo "== exit $rc after $(elapsed "$start" "$end")" >>"$log"
  end_chroot_processes | tee -a "$log" || true
  codes+=("$rc")
  times+=("$(elapsed "$start" "$end")")
  echo "   exit $rc, wall time ${times[-1]}"
  if [ "$rc" != 0 ]; then
    failed=1
    echo "---- last 40 lines of $log"
    tail -n 40 "$log"
    echo "----"
  fi
done

echo
echo "== fresh machine check of $sha in $root_dir"
for i in "${!commands[@]}"; do
  printf '%s\n' "   [$((i + 1))] exit ${codes[$i]}  ${times[$i]}  ${commands[$i]}"
done
[ "$failed" = 0 ] && echo "== all ${#commands[@]} commands passed" ||
  echo "== FAILED: at least one command exited non-zero"
exit "$failed"
