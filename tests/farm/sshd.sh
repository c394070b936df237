#!/usr/bin/env bash
# An ssh server on 127.0.0.1 for the farm tests' GNU parallel run over ssh: host and client keys made for
# it, a random port, key login as the current user only, everything below DIR.
#
#   tests/farm/sshd.sh start DIR   # then `ssh -F DIR/ssh_config localhost` logs in (PARALLEL_SSH uses it)
#   tests/farm/sshd.sh stop DIR
#
# Exit status 77 (ctest's skip) with one line on stderr where no server can start: not root (sshd needs
# it to change user), or Debian's openssh-server missing. Any other failure exits 1 with the log's end.
set -uo pipefail
action=${1:?start or stop} dir=${2:?a folder for the server}

if [[ $action == stop ]]; then
    if [[ -f $dir/sshd.pid ]]; then
        pid=$(cat "$dir/sshd.pid")
        kill "$pid" 2> /dev/null
        for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
        kill -9 "$pid" 2> /dev/null
    fi
    exit 0
fi
skip() {
    echo "farm: skipped: $*" >&2
    exit 77
}
[[ $(id -u) -eq 0 ]] || skip "an ssh server for the GNU parallel over ssh test needs root"
[[ -x /usr/sbin/sshd ]] || skip "sshd is not installed (.ci/setup installs openssh-server)"
command -v ssh > /dev/null || skip "ssh is not installed (openssh-client)"

mkdir -p "$dir" /run/sshd
ssh-keygen -q -t ed25519 -N '' -f "$dir/host_key" || exit 1
ssh-keygen -q -t ed25519 -N '' -f "$dir/client_key" || exit 1
cp "$dir/client_key.pub" "$dir/authorized_keys"
for _ in $(seq 50); do
    port=$((30000 + RANDOM % 9000))
    (echo > "/dev/tcp/127.0.0.1/$port") 2> /dev/null || break
done
/usr/sbin/sshd -f /dev/null -h "$dir/host_key" -p "$port" -o ListenAddress=127.0.0.1 \
    -o PidFile="$dir/sshd.pid" -o AuthorizedKeysFile="$dir/authorized_keys" -o StrictModes=no -o UsePAM=no \
    -o PasswordAuthentication=no -o KbdInteractiveAuthentication=no -o PermitRootLogin=prohibit-password \
    -o "AllowUsers=$(id -un)" -o MaxStartups=50 -o MaxSessions=50 -E "$dir/sshd.log" || {
    echo "farm: sshd did not start" >&2
    tail -n 20 "$dir/sshd.log" >&2
    exit 1
}
cat > "$dir/ssh_config" << EOF
Host localhost
    HostName 127.0.0.1
    Port $port
    User $(id -un)
    IdentityFile $dir/client_key
    IdentitiesOnly yes
    StrictHostKeyChecking no
    UserKnownHostsFile /dev/null
    LogLevel ERROR
    BatchMode yes
EOF
for _ in $(seq 50); do
    ssh -F "$dir/ssh_config" localhost true 2> /dev/null && exit 0
    sleep 0.1
done
echo "farm: cannot log in to the test's sshd on port $port" >&2
tail -n 20 "$dir/sshd.log" >&2
ssh -F "$dir/ssh_config" localhost true >&2
exit 1
