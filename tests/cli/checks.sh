# What the command-line tests share: a fresh working directory, removed on exit, and two checks
# that count failures. Sourced; the test ends with `exit $((failures > 0))`.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
failures=0
check() {  # check DESCRIPTION COMMAND... : the command must succeed
  if "${@:2}"; then echo "ok: $1"; else echo "FAILED: $1"; failures=$((failures + 1)); fi
}
expect_exit() {  # expect_exit CODE DESCRIPTION -- COMMAND...
  local want=$1 what=$2; shift 3
  "$@" >out.txt 2>err.txt
  local got=$?
  if [ "$got" -eq "$want" ]; then echo "ok: $what (exit $got)"; else
    echo "FAILED: $what: exit $got, wanted $want"; cat err.txt; failures=$((failures + 1)); fi
}
