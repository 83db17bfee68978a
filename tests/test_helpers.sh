# The checks the shell tests share: source this file after setting `work` (the work folder).
#   fail MESSAGE                        count a failure and print it
#   expect_status WANT WHAT COMMAND...  run COMMAND, stdout to $work/out.txt and stderr to
#                                       $work/err.txt, and check its exit status
#   expect_in FILE TEXT WHAT            FILE contains TEXT
#   finish NAME                         exit 1 if anything failed, else report that NAME passed
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
expect_status() {  # expected, description, command...
  local want=$1 what=$2; shift 2
  "$@" > "$work/out.txt" 2> "$work/err.txt"
  local got=$?
  [ "$got" -eq "$want" ] || fail "$what: exit status $got, expected $want ($(head -c 400 "$work/err.txt"))"
}
expect_in() {  # file, text, description
  grep -qF -- "$2" "$1" || fail "$3: '$2' not in $1: $(head -c 400 "$1")"
}
finish() {
  if [ "$failures" -gt 0 ]; then echo "$failures failure(s)"; exit 1; fi
  echo "all $1 checks passed"
}
