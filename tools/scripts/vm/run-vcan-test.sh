#!/usr/bin/env bash
# Runs statically linked programs inside a small QEMU VM whose Debian kernel has SocketCAN,
# with vcan0 and lo up (docs/platform-linux.md, /work/shared/docs/qemu-vcan.md).
#
# Usage: tools/scripts/vm/run-vcan-test.sh [options] FILE... -- COMMAND [ARG...]
#   FILE...         static executables or data files, copied to /opt/test in the VM
#                   (COMMAND runs there, with /opt/test first on PATH)
#   --module M      load one more kernel module after the CAN ones; M relative to
#                   lib/modules/<version>/, e.g. kernel/net/sched/sch_plug.ko (repeatable)
#   --timeout S     wall-clock limit of the VM run (default 180)
#   --memory MB     VM memory (default 256)
#   --txqueuelen N  vcan0 queue length (default: the driver's)
#   LIDARWX_VM_ACCEL=kvm (environment) boots with KVM instead of software emulation
#
# Prints the VM console, then exactly one line "LIDARWX-VM-RESULT: PASS" or "... FAIL (...)"
# (from the VM) and a timing line. Exit status: 0 PASS, 1 FAIL or error, 2 usage,
# 77 skipped because qemu-system-x86_64, busybox-static or cpio is missing (with
# LIDARWX_VM_REQUIRE=1 that is a failure instead: CI must not skip).
#
# The kernel: the package linux-image-amd64 depends on, resolved now with apt-cache,
# fetched with apt-get download and cached in ${LIDARWX_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/lidarwx-vm}
# (the .deb, about 70 MB, and the few files taken out of it).
set -euo pipefail

usage() { sed -n '2,/^set -euo/p' "$0" | sed -e '/^set -euo/d' -e 's/^# \{0,1\}//' >&2; exit 2; }

timeout_s=180
memory_mb=256
txqueuelen=""
extra_modules=()
files=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --module) [[ $# -ge 2 ]] || usage; extra_modules+=("$2"); shift 2 ;;
    --timeout) [[ $# -ge 2 ]] || usage; timeout_s="$2"; shift 2 ;;
    --memory) [[ $# -ge 2 ]] || usage; memory_mb="$2"; shift 2 ;;
    --txqueuelen) [[ $# -ge 2 ]] || usage; txqueuelen="$2"; shift 2 ;;
    -h|--help) usage ;;
    --) shift; break ;;
    -*) echo "run-vcan-test: unknown option '$1'" >&2; usage ;;
    *) files+=("$1"); shift ;;
  esac
done
[[ $# -ge 1 ]] || { echo "run-vcan-test: no command after --" >&2; usage; }
command_args=("$@")

skip_or_fail() {
  if [[ "${LIDARWX_VM_REQUIRE:-0}" == 1 ]]; then
    echo "run-vcan-test: FAIL: $1 (LIDARWX_VM_REQUIRE=1)" >&2
    exit 1
  fi
  echo "run-vcan-test: SKIPPED: $1 (tools/scripts/install-deps.sh installs it)"
  exit 77
}
command -v qemu-system-x86_64 >/dev/null || skip_or_fail "qemu-system-x86_64 is not installed (Debian package qemu-system-x86)"
command -v cpio >/dev/null || skip_or_fail "cpio is not installed"
busybox=/bin/busybox
if [[ ! -x $busybox ]] || ! dpkg-query -W -f='${Status}' busybox-static 2>/dev/null | grep -q "install ok installed"; then
  skip_or_fail "busybox-static is not installed (a static /bin/busybox)"
fi

for f in "${files[@]}"; do
  [[ -f $f ]] || { echo "run-vcan-test: FAIL: no such file: $f" >&2; exit 1; }
  if LC_ALL=C readelf -l "$f" 2>/dev/null | grep -q 'program interpreter'; then
    echo "run-vcan-test: FAIL: $f is dynamically linked; the VM has no libc: link with -static" >&2
    exit 1
  fi
done

# ---- the kernel ---------------------------------------------------------------------------
cache="${LIDARWX_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/lidarwx-vm}"
mkdir -p "$cache"
pkg="$(apt-cache depends linux-image-amd64 2>/dev/null |
       awk '$1 == "Depends:" && $2 ~ /^linux-image-[0-9]/ {print $2; exit}')" || true
if [[ -z $pkg ]]; then
  # No package lists (or no network yet): fall back to the newest kernel already cached.
  pkg="$(ls -1 "$cache" 2>/dev/null | grep '^linux-image-[0-9]' | sort -V | tail -1 || true)"
  [[ -n $pkg ]] || { echo "run-vcan-test: FAIL: apt-cache depends linux-image-amd64 names no kernel package; run apt-get update" >&2; exit 1; }
  echo "run-vcan-test: apt-cache names no kernel; using the cached $pkg"
fi
kdir="$cache/$pkg"
mkdir -p "$kdir"
deb="$(ls -1 "$kdir"/*.deb 2>/dev/null | head -1 || true)"
if [[ -z $deb ]]; then
  echo "run-vcan-test: downloading $pkg into $kdir"
  (cd "$kdir" && apt-get download "$pkg" 2>&1 | grep -v '^W: Download is performed unsandboxed' || true)
  deb="$(ls -1 "$kdir"/*.deb 2>/dev/null | head -1 || true)"
  [[ -n $deb ]] || { echo "run-vcan-test: FAIL: apt-get download $pkg failed" >&2; exit 1; }
fi
kver="${pkg#linux-image-}"
can_modules=(kernel/net/can/can.ko kernel/net/can/can-raw.ko
             kernel/drivers/net/can/dev/can-dev.ko kernel/drivers/net/can/vcan.ko)
modules=("${can_modules[@]}" "${extra_modules[@]}")
# Take out of the .deb only what this run needs and is not cached yet.
root="$kdir/root"
missing=()
[[ -f $root/boot/vmlinuz-$kver ]] || missing+=("./boot/vmlinuz-$kver")
for m in "${modules[@]}"; do
  [[ -f $root/lib/modules/$kver/$m ]] || missing+=("./lib/modules/$kver/$m")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  mkdir -p "$root"
  if ! dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$root" "${missing[@]}"; then
    echo "run-vcan-test: FAIL: not in $deb: ${missing[*]}" >&2
    exit 1
  fi
fi

# ---- the initramfs ------------------------------------------------------------------------
work="$(mktemp -d "${TMPDIR:-/tmp}/lidarwx-vm.XXXXXX")"
trap 'rm -rf "$work"' EXIT
initrd="$work/initrd"
mkdir -p "$initrd"/{bin,sbin,usr/bin,usr/sbin,proc,sys,dev,tmp,modules,opt/test}
cp "$busybox" "$initrd/bin/busybox"
module_names=()
for m in "${modules[@]}"; do
  cp "$root/lib/modules/$kver/$m" "$initrd/modules/"
  module_names+=("$(basename "$m")")
done
for f in "${files[@]}"; do
  cp "$f" "$initrd/opt/test/"
done

quote() {  # single-quoted words for the VM's ash: ' becomes '\''
  local out="" w
  for w in "$@"; do
    out+="'$(printf '%s' "$w" | sed "s/'/'\\\\''/g")' "
  done
  printf '%s' "${out% }"
}
# The command goes into its own script: no quoting games inside /init.
quote "${command_args[@]}" > "$initrd/opt/test/.command"
echo >> "$initrd/opt/test/.command"
txq_cmd=""
[[ -z $txqueuelen ]] || txq_cmd="ip link set vcan0 txqueuelen $txqueuelen || fail 'vcan0 txqueuelen'"

cat > "$initrd/init" <<INIT
#!/bin/busybox sh
/bin/busybox --install -s
mount -t devtmpfs devtmpfs /dev
exec </dev/console >/dev/console 2>&1
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t tmpfs tmpfs /tmp
fail() { echo "LIDARWX-VM-RESULT: FAIL (\$1)"; sync; poweroff -f; }
for m in ${module_names[*]}; do
  insmod /modules/\$m || fail "insmod \$m"
done
ip link set lo up || fail "ip link set lo up"
ip link add dev vcan0 type vcan || fail "ip link add vcan0"
$txq_cmd
ip link set vcan0 up || fail "ip link set vcan0 up"
cd /opt/test
export PATH=/opt/test:/bin:/sbin:/usr/bin:/usr/sbin
echo "LIDARWX-VM: kernel \$(uname -r), running: \$(cat /opt/test/.command)"
sh /opt/test/.command
rc=\$?
if [ \$rc -eq 0 ]; then
  echo "LIDARWX-VM-RESULT: PASS"
else
  echo "LIDARWX-VM-RESULT: FAIL (exit \$rc)"
fi
sync
poweroff -f
INIT
chmod +x "$initrd/init"
(cd "$initrd" && find . | cpio -o -H newc --quiet | gzip -1) > "$work/initrd.gz"

# ---- boot ---------------------------------------------------------------------------------
# Software emulation by default: on this workplace's machines /dev/kvm can exist and be
# writable while a KVM guest never gets past the BIOS (seen: no kernel output in 180 s).
# LIDARWX_VM_ACCEL=kvm asks for KVM where it is known to work.
accel="${LIDARWX_VM_ACCEL:-tcg}"
log="$work/console.log"
start_ms=$(( $(date +%s%N) / 1000000 ))
set +e
timeout --kill-after=10 "$timeout_s" qemu-system-x86_64 -accel "$accel" -m "$memory_mb" -smp 1 \
  -nographic -no-reboot -kernel "$root/boot/vmlinuz-$kver" -initrd "$work/initrd.gz" \
  -append "console=ttyS0 quiet panic=-1" </dev/null 2>&1 | tr -d '\r' | tee "$log"
qemu_rc=${PIPESTATUS[0]}
set -e
elapsed_ms=$(( $(date +%s%N) / 1000000 - start_ms ))
printf 'run-vcan-test: VM run took %d.%03d s wall time (%s, kernel %s)\n' \
  $((elapsed_ms / 1000)) $((elapsed_ms % 1000)) "$accel" "$kver"
if grep -qx 'LIDARWX-VM-RESULT: PASS' "$log"; then
  exit 0
fi
if [[ $qemu_rc -eq 124 || $qemu_rc -eq 137 ]]; then
  echo "run-vcan-test: FAIL: no result within ${timeout_s} s (timeout)"
elif ! grep -q '^LIDARWX-VM-RESULT: ' "$log"; then
  echo "run-vcan-test: FAIL: the VM printed no result line (qemu exit $qemu_rc)"
fi
exit 1
