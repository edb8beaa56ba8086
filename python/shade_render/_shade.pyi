"""Type stubs of ``shade_render._shade``, the Rust module of the wheel (use ``shade_render``)."""

from typing import Any, List, Optional, Tuple

MAX_IMAGE_SIDE: int

class ShadeError(Exception):
    """Base class of every error shade_render raises."""

class SceneError(ShadeError):
    """A bad scene: file, line, column, key and range, as the CLI says it."""

class GpuError(ShadeError):
    """No adapter, a device error, a GPU limit or a failed readback."""

class GoldenError(ShadeError):
    """A golden check that failed or could not be made."""

class MismatchError(GoldenError):
    """An image differs from its reference beyond the tolerance."""

    report: str
    reference: str
    actual: str
    diff: str
    report_json: str

class MissingReferenceError(GoldenError):
    """There is no reference image yet."""

    reference: str

class BlessRefusedError(GoldenError):
    """Blessing was asked for while CI is set."""

class InternalError(ShadeError):
    """A Rust panic inside shade, caught at the boundary."""

def headless_environment() -> List[Tuple[str, str]]: ...
def render(
    kind: str,
    source: Any,
    width: Optional[int] = None,
    height: Optional[int] = None,
    mode: Optional[str] = None,
) -> Tuple[bytearray, int, int]: ...
def render_f32(
    kind: str,
    source: Any,
    width: Optional[int] = None,
    height: Optional[int] = None,
    mode: Optional[str] = None,
) -> Tuple[bytearray, int, int]: ...
def device_made() -> bool: ...
def adapter() -> str: ...
def backend() -> str: ...
def encode_png(pixels: bytes, width: int, height: int) -> bytes: ...
def in_ci() -> bool: ...
def compare(
    reference: bytes,
    reference_size: Tuple[int, int],
    actual: bytes,
    actual_size: Tuple[int, int],
    preset: str,
    overrides: Optional[str] = None,
) -> Tuple[str, List[str], str, bytearray, int, int]: ...
def check(
    name: str,
    pixels: bytes,
    size: Tuple[int, int],
    refs: str,
    out: str,
    preset: str,
    overrides: Optional[str] = None,
    bless: Optional[str] = None,
) -> Tuple[str, Optional[str]]: ...
def verify(
    kind: str,
    source: Any,
    name: str,
    out: str,
    width: Optional[int] = None,
    height: Optional[int] = None,
    mode: Optional[str] = None,
) -> Tuple[bool, str, Optional[str]]: ...
def check_folder(
    folder: str,
    refs: str,
    out: str,
    preset: str,
    overrides: Optional[str] = None,
    bless: Optional[str] = None,
    junit: Optional[str] = None,
) -> str: ...
def _test_panic() -> None:
    """Internal: panics inside the boundary's guard (for the test that shows it)."""
