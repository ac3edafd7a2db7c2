# expect_abort.sh REGEX COMMAND...: passes when COMMAND exits nonzero and
# its output (shown) has a line matching REGEX (grep -E).
regex=$1
shift
output=$("$@" 2>&1)
status=$?
printf '%s\n' "$output"
if [ "$status" -eq 0 ]; then
  echo "expect_abort: the command succeeded; it should have failed" >&2
  exit 1
fi
if ! printf '%s\n' "$output" | grep -Eq -- "$regex"; then
  echo "expect_abort: no line matches '$regex'" >&2
  exit 1
fi
