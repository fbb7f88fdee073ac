#!/usr/bin/env bash
# Writes qocsim.1 with help2man: the top-level --help, then every command's --help as a section
# of its own (COMMANDS), and the exit codes. Usage: man_page.sh QOCSIM_BINARY OUTPUT
set -euo pipefail
qocsim=$1 out=$2
include=$(mktemp)
trap 'rm -f "$include"' EXIT
{
  echo "[COMMANDS]"
  for cmd in $("$qocsim" completion bash | sed -n 's/^    \([a-z]*\)) flags=.*/\1/p'); do
    echo ".SS \"qocsim $cmd\""
    echo ".nf"
    "$qocsim" "$cmd" --help | sed -e 's/\\/\\\\/g' -e 's/^\./\\\&./'
    echo ".fi"
  done
  echo "[EXIT STATUS]"
  "$qocsim" --help | sed -n 's/^Exit codes: //p'  # the footer of every --help
  echo "[SEE ALSO]"
  echo "docs/cli.md, docs/model.md and docs/outputs.md in the qocsim repository."
} >"$include"
help2man --no-info --no-discard-stderr --name "multi-AGV rendezvous over a 5G edge loop" \
  --include "$include" --output "$out" "$qocsim"
