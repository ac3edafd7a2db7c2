"""The client's exceptions, and the one place grpc errors become them.

Every RPC of :class:`gyrocomp.Client` goes through :func:`translate`, so a
caller sees a :class:`GyrocompError` subclass, never a ``grpc.RpcError``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import re
from typing import Iterator

import grpc

from gyrocomp import exit_codes


class GyrocompError(Exception):
    """Base class of every error the client raises.

    ``code`` is the gRPC status code (None for client-side errors),
    ``exit_code`` the CLI exit code for it.
    """

    exit_code: int = exit_codes.SOFTWARE

    def __init__(self, message: str, code: grpc.StatusCode | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.code = code


@dataclasses.dataclass(frozen=True)
class Violation:
    """One line of an invalid spec: the field, its value and what is allowed."""

    field: str
    value: str
    allowed: str


_VIOLATION = re.compile(r"^\s*(?P<field>[\w.\[\]]+) = (?P<value>.*?): allowed (?P<allowed>.*)$")


class InvalidSpec(GyrocompError, ValueError):
    """The server (or the JSON parser) refused the spec or an argument.

    ``message`` is the server's text ("invalid spec (2 violations): ..."),
    ``violations`` its lines parsed, ``fields`` the names they blame.
    """

    exit_code = exit_codes.REFUSED

    def __init__(self, message: str, code: grpc.StatusCode | None = None) -> None:
        super().__init__(message, code)
        self.violations = [
            Violation(m["field"], m["value"], m["allowed"])
            for m in (_VIOLATION.match(line) for line in message.splitlines())
            if m
        ]

    @property
    def fields(self) -> list[str]:
        """The spec fields named by the violations, e.g. ``gyratory.tilt_deg``."""
        return [v.field for v in self.violations]


class Refused(GyrocompError):
    """The server refused the request for its state or limits
    (FAILED_PRECONDITION, RESOURCE_EXHAUSTED, ALREADY_EXISTS)."""

    exit_code = exit_codes.REFUSED


class NotFound(GyrocompError):
    """No such job or sweep."""

    exit_code = exit_codes.NOT_FOUND


class Unavailable(GyrocompError):
    """The daemon cannot be reached, or did not answer in time."""

    exit_code = exit_codes.UNAVAILABLE


class Unauthenticated(GyrocompError):
    """The daemon wants a (different) bearer token."""

    exit_code = exit_codes.REFUSED


class JobFailed(GyrocompError):
    """The job ended FAILED; ``failure_reason`` says why, ``job`` is the job."""

    exit_code = exit_codes.JOB_FAILED

    def __init__(self, job: object, failure_reason: str) -> None:
        super().__init__(f"job {getattr(job, 'id', job)} failed: {failure_reason}")
        self.job = job
        self.failure_reason = failure_reason


class JobCancelled(GyrocompError):
    """The job ended CANCELLED."""

    exit_code = exit_codes.JOB_CANCELLED

    def __init__(self, job: object, failure_reason: str = "") -> None:
        reason = f": {failure_reason}" if failure_reason else ""
        super().__init__(f"job {getattr(job, 'id', job)} was cancelled{reason}")
        self.job = job
        self.failure_reason = failure_reason


class WaitTimeout(GyrocompError, TimeoutError):
    """``wait`` gave up before the job finished."""


_BY_CODE: dict[grpc.StatusCode, type[GyrocompError]] = {
    grpc.StatusCode.INVALID_ARGUMENT: InvalidSpec,
    grpc.StatusCode.OUT_OF_RANGE: InvalidSpec,
    grpc.StatusCode.NOT_FOUND: NotFound,
    grpc.StatusCode.FAILED_PRECONDITION: Refused,
    grpc.StatusCode.RESOURCE_EXHAUSTED: Refused,
    grpc.StatusCode.ALREADY_EXISTS: Refused,
    grpc.StatusCode.UNAVAILABLE: Unavailable,
    grpc.StatusCode.DEADLINE_EXCEEDED: Unavailable,
    grpc.StatusCode.UNAUTHENTICATED: Unauthenticated,
    grpc.StatusCode.PERMISSION_DENIED: Unauthenticated,
}


def from_rpc_error(error: grpc.RpcError) -> GyrocompError:
    """The GyrocompError for a failed call (a grpc.Call carries code and details)."""
    code = error.code() if hasattr(error, "code") else None
    details = (error.details() if hasattr(error, "details") else None) or str(error)
    cls = _BY_CODE.get(code, GyrocompError) if code is not None else GyrocompError
    return cls(details, code)


@contextlib.contextmanager
def translate() -> Iterator[None]:
    """Turns a grpc.RpcError raised inside into the matching GyrocompError."""
    try:
        yield
    except grpc.RpcError as error:
        raise from_rpc_error(error) from None
