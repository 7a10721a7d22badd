"""Build the three mil FMUs with pythonfmu, cached by content hash (``mil build``).

Each FMU is staged in a temporary folder under per-FMU module names, because every
pythonfmu FMU in one process shares one interpreter and one ``sys.modules``:

    mil_<name>_fmu.py   the wrapper (fmus/<name>/<name>_fmu.py)
    mil_<name>_fmi.py   fmus/fmi_base.py
    <name>_core.py      the pure core (flat import inside the FMU)
    <name>_*.py         the folder's other modules, e.g. <name>_adapter.py (inputs -> step
                        -> outputs on the core, shared with mil's in-process reference loop)
    lstm/               predictor only: weights.npz + meta.json

The content hash covers every staged file, the predictor's resources, this file and the
pythonfmu version; an FMU whose content hash matches the ``<name>.fmu.sha256`` next to it is
reused. Builds are reproducible: the same sources give a byte-identical ``.fmu`` (the
archive's entries are sorted and carry a fixed timestamp and mode, the model description's
GUID is derived from the content hash and its generation time is left out), so the file's
SHA-256 (:attr:`BuildResult.sha256`, what ``mil build`` prints and the report shows)
identifies the sources. Works offline (pythonfmu ships its binaries). Nothing here imports
``mil``.
"""
from __future__ import annotations

import hashlib
import os
import re
import shutil
import sys
import tempfile
import uuid
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_OUT_DIR = HERE.parent / "build" / "fmus"
DEFAULT_PREDICTOR_RESOURCES = HERE / "predictor" / "resources"
FMU_NAMES = ("plant", "predictor", "controller", "driver")
PREDICTOR_RESOURCE_FILES = ("weights.npz", "meta.json")

# pythonfmu options written into the model description's <CoSimulation> element
FMI_OPTIONS = {
    "canGetAndSetFMUstate": True,
    "canSerializeFMUstate": True,
    "canHandleVariableCommunicationStepSize": True,
    "canBeInstantiatedOnlyOncePerProcess": False,
    "needsExecutionTool": True,  # a Python interpreter (libpython) must be available
}


#: Timestamp of every archive entry (the earliest a zip can store): reproducible builds.
ZIP_DATE_TIME = (1980, 1, 1, 0, 0, 0)
ZIP_FILE_MODE = 0o100644  # a regular file, rw-r--r--


@dataclass
class FmuSources:
    """What goes into one FMU: staged file names and the folders copied beside them."""

    name: str
    sources: dict[str, Path]  # staged file name -> source
    data_dirs: dict[str, Path] = field(default_factory=dict)  # staged folder -> source folder

    @property
    def script(self) -> str:
        """The wrapper's file name inside the FMU."""
        return f"mil_{self.name}_fmu.py"


@dataclass
class BuildResult:
    """One FMU of a build: where it is, whether it was rebuilt, its two hashes."""

    name: str
    path: Path
    rebuilt: bool
    digest: str  # content hash of the sources (the cache key)
    sha256: str  # SHA-256 of the .fmu file (what the report shows)


def fmu_sources(predictor_resources: str | Path | None = None) -> dict[str, FmuSources]:
    """What goes into each of the shipped FMUs."""
    specs = {name: folder_sources(HERE / name) for name in FMU_NAMES}
    specs["predictor"].data_dirs["lstm"] = Path(predictor_resources
                                                or DEFAULT_PREDICTOR_RESOURCES)
    return specs


def folder_sources(folder: str | Path) -> FmuSources:
    """What goes into the FMU of one folder ``<name>/`` (a shipped one, or your own: see
    docs/extending.md): the wrapper ``<name>_fmu.py``, ``fmi_base.py`` and every other
    ``<name>_*.py`` (core, adapter, ...) under its own name; the FMU is named after the
    folder. Raises FileNotFoundError naming what is missing."""
    folder = Path(folder)
    name = folder.name
    if not name.isidentifier():
        raise FileNotFoundError(f"FMU folder {folder}: its name {name!r} must be a Python "
                                "identifier (it names the FMU and its modules)")
    wrapper = folder / f"{name}_fmu.py"
    if not wrapper.is_file():
        raise FileNotFoundError(f"FMU folder {folder}: no wrapper {wrapper.name} (the FMU "
                                f"{name!r} needs {name}_fmu.py; see docs/extending.md)")
    sources = {f"mil_{name}_fmu.py": wrapper, f"mil_{name}_fmi.py": HERE / "fmi_base.py"}
    for module in sorted(folder.glob(f"{name}_*.py")):
        if module != wrapper:
            sources[module.name] = module
    return FmuSources(name, sources)


def _pythonfmu_version() -> str:
    from pythonfmu import __version__

    return str(__version__)


def content_hash(spec: FmuSources) -> str:
    """SHA-256 of everything that ends up in (or shapes) the FMU."""
    h = hashlib.sha256()
    h.update(f"pythonfmu {_pythonfmu_version()}\n".encode())
    h.update(Path(__file__).read_bytes())
    for staged, src in sorted(spec.sources.items()):
        h.update(f"\0{staged}\0".encode())
        h.update(src.read_bytes())
    for staged, folder in sorted(spec.data_dirs.items()):
        for f in sorted(p for p in folder.rglob("*") if p.is_file()):
            h.update(f"\0{staged}/{f.relative_to(folder).as_posix()}\0".encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def _check_inputs(spec: FmuSources) -> None:
    for src in spec.sources.values():
        if not src.is_file():
            raise FileNotFoundError(f"FMU {spec.name!r}: source file missing: {src}")
    for folder in spec.data_dirs.values():
        missing = [f for f in PREDICTOR_RESOURCE_FILES if not (folder / f).is_file()]
        if missing:
            raise FileNotFoundError(
                f"FMU {spec.name!r}: resource file(s) {', '.join(missing)} missing in {folder} "
                "(export trained weights with `mil train`, or point predictor_resources (`mil build --predictor-resources`) "
                "at a folder with weights.npz + meta.json)")


def build_fmu(spec: FmuSources, out_dir: str | Path, force: bool = False) -> BuildResult:
    """Build one FMU into ``out_dir/<name>.fmu`` unless an up-to-date one is there."""
    _check_inputs(spec)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    target = out / f"{spec.name}.fmu"
    stamp = out / f"{spec.name}.fmu.sha256"
    digest = content_hash(spec)
    if not force and target.is_file() and stamp.is_file() \
            and stamp.read_text().strip() == digest:
        return BuildResult(spec.name, target, False, digest, file_sha256(target))

    from pythonfmu import FmuBuilder

    with tempfile.TemporaryDirectory(prefix=f"mil_{spec.name}_stage_") as tmp:
        stage = Path(tmp)
        for staged, src in spec.sources.items():
            shutil.copy2(src, stage / staged)
        for staged, folder in spec.data_dirs.items():
            (stage / staged).mkdir()
            for f in PREDICTOR_RESOURCE_FILES:
                shutil.copy2(folder / f, stage / staged / f)
        project_files = [stage / n for n in spec.sources if n != spec.script]
        project_files += [stage / n for n in spec.data_dirs]
        partial = out / f".{spec.name}.{os.getpid()}.partial.fmu"  # concurrent builds
        modules = [Path(n).stem for n in spec.sources]
        saved_path = list(sys.path)
        # pythonfmu imports the staged modules in this process (an FMU of the same name
        # loaded earlier must not stand in for them) and leaves the staging folder on
        # sys.path: build with a clean slate, then put everything back as it was.
        saved_modules = {m: sys.modules.pop(m) for m in modules if m in sys.modules}
        try:
            options = dict(FMI_OPTIONS)
            if spec.name == "predictor":  # one doStep = one frame at the model's sample time
                options["canHandleVariableCommunicationStepSize"] = False
            FmuBuilder.build_FMU(stage / spec.script, dest=partial,
                                 project_files=project_files, **options)
        finally:
            sys.path[:] = saved_path
            for m in modules:
                sys.modules.pop(m, None)
            sys.modules.update(saved_modules)
        _normalise_archive(partial, digest)
        os.replace(partial, target)
    stamp.write_text(digest + "\n")
    return BuildResult(spec.name, target, True, digest, file_sha256(target))


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _normalise_archive(path: Path, digest: str) -> None:
    """Rewrite pythonfmu's archive so that the same sources give the same bytes.

    pythonfmu writes entries in file-system order with their modification times, a random
    GUID (uuid1) and the build time into the model description; here the entries are sorted,
    dated :data:`ZIP_DATE_TIME` with mode :data:`ZIP_FILE_MODE`, the GUID is derived from the
    content hash and the optional ``generationDateAndTime`` attribute is dropped.
    """
    with zipfile.ZipFile(path) as z:
        entries = [(info, z.read(info)) for info in z.infolist() if not info.is_dir()]
    guid = "{" + str(uuid.UUID(digest[:32])) + "}"
    normalised = []
    for info, data in sorted(entries, key=lambda e: e[0].filename):
        if info.filename == "modelDescription.xml":
            text = data.decode("utf-8")
            text = re.sub(r'guid="[^"]*"', f'guid="{guid}"', text, count=1)
            text = re.sub(r'\s*generationDateAndTime="[^"]*"', "", text, count=1)
            data = text.encode("utf-8")
        fixed = zipfile.ZipInfo(info.filename, date_time=ZIP_DATE_TIME)
        fixed.compress_type = info.compress_type
        fixed.external_attr = ZIP_FILE_MODE << 16
        fixed.create_system = 3  # Unix, whatever the host: the mode bits are read as Unix
        normalised.append((fixed, data))
    with zipfile.ZipFile(path, "w") as z:
        for info, data in normalised:
            z.writestr(info, data)


def build_all_results(out_dir: str | Path | None = None, force: bool = False,
                      predictor_resources: str | Path | None = None,
                      names: tuple[str, ...] | list[str] = FMU_NAMES,
                      folders: tuple[str | Path, ...] | list[str | Path] = ()
                      ) -> list[BuildResult]:
    """Build (or reuse) the named shipped FMUs and the FMUs of ``folders`` (your own, each
    named after its folder); returns what was built and what was reused."""
    out = Path(out_dir) if out_dir is not None else DEFAULT_OUT_DIR
    specs = fmu_sources(predictor_resources)
    unknown = [n for n in names if n not in specs]
    if unknown:
        raise ValueError(f"unknown FMU name(s) {unknown}; expected some of {list(FMU_NAMES)}")
    todo = [specs[n] for n in names]
    for folder in folders:
        spec = folder_sources(folder)
        if spec.name in FMU_NAMES or spec.name in {t.name for t in todo[len(names):]}:
            raise FileNotFoundError(f"FMU folder {folder}: the name {spec.name!r} is taken "
                                    "(a shipped FMU or another folder); rename the folder")
        todo.append(spec)
    for spec in todo:  # report every missing input before building anything
        _check_inputs(spec)
    return [build_fmu(spec, out, force) for spec in todo]


def build_all(out_dir: str | Path | None = None, force: bool = False,
              predictor_resources: str | Path | None = None) -> dict[str, Path]:
    """Build the three FMUs into ``out_dir`` (default ``build/fmus/``); name -> path."""
    results = build_all_results(out_dir, force, predictor_resources)
    return {r.name: r.path for r in results}
