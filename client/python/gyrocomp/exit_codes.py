"""Exit codes of ``python3 -m gyrocomp``: the same numbers as the C++ ``gyrocomp``
(client/cli/exit_codes.h), so a script may call either.

docs/python.md and docs/cli.md list them.
"""

OK = 0
SOFTWARE = 1  # any other error (an unexpected server error, a file that cannot be written)
JOB_FAILED = 2  # the job ended FAILED (watch, wait, submit --watch)
JOB_CANCELLED = 3  # the job ended CANCELLED
NOT_FOUND = 4  # no such job or sweep
REFUSED = 5  # refused by the server: invalid spec or argument, a limit, a job in the
#              wrong state, or a missing or wrong bearer token
USAGE = 64  # bad command line: flags, units, an unreadable --spec file (EX_USAGE)
UNAVAILABLE = 69  # the daemon cannot be reached (EX_UNAVAILABLE)
