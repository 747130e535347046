"""The layers of docs/architecture.md hold: no module imports from a layer above its own, however it
imports (relative or absolute, `import_module` included), no import circle between modules, and the
rooms the architecture's table marks bpy-free hold no `import bpy` at any depth and import none when
loaded (in a fresh interpreter)."""

import ast
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "illumination_lab"  # the name the checkout loads as (samples/lab.py) and the extension's own
LAYERS = ("core", "nodes", "addon", "renderers", "sheets", "operators", "ui")  # bottom to top
TOP = len(LAYERS)  # the package's root __init__ (register, unregister): above every room


def modules() -> dict[str, Path]:
    out = {"": ROOT / "__init__.py"}  # the root, by its empty name
    for room in LAYERS:
        for path in (ROOT / room).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def layer(name: str) -> int:
    return LAYERS.index(name.split(".")[0]) if name else TOP


def resolve(package: list[str], text: str) -> str | None:
    """A module name as import_module reads it relative to `package`, in the checkout's own names, or None
    where it names something outside the add-on."""
    if text.startswith("."):
        level = len(text) - len(text.lstrip("."))
        return ".".join([*package[: len(package) - (level - 1)], *filter(None, text[level:].split("."))])
    if text == PACKAGE or text.startswith(PACKAGE + "."):
        return text[len(PACKAGE) + 1 :]
    return None


def strings(tree: ast.Module) -> dict[str, str]:
    """The module's top-level string constants (PACKAGE = __package__.rpartition(".")[0] included)."""
    out = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            value = node.value
            if isinstance(value, ast.Constant) and isinstance(value.value, str):
                out[node.targets[0].id] = value.value
            elif "__package__" in ast.unparse(value) and "rpartition" in ast.unparse(value):
                out[node.targets[0].id] = ".."  # the package above this module's
    return out


def dynamic_target(call: ast.Call, package: list[str], consts: dict[str, str]) -> str | None:
    """What an import_module(name[, package]) call imports, as far as its text says."""
    arg = call.args[0] if call.args else None
    if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
        text = arg.value
    elif isinstance(arg, ast.Name) and arg.id in consts:
        text = consts[arg.id]
    elif isinstance(arg, ast.JoinedStr):  # f".{module}": the fixed head says which package
        head = arg.values[0].value if isinstance(arg.values[0], ast.Constant) else ""
        text = head.rstrip(".") if head.strip(".") else head[: len(head) - len(head.lstrip("."))] or ""
    else:
        raise AssertionError(f"an import_module call the layer check cannot read: {ast.unparse(call)}")
    return resolve(package, text)


def imports(name: str, path: Path) -> set[str]:
    """The package modules `name` imports at any depth of its code: relative and absolute imports, and
    importlib.import_module / __import__ calls."""
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    package = [p for p in package if p]
    tree = ast.parse(path.read_text())
    consts = strings(tree)
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)]
                target = [*base, *(node.module.split(".") if node.module else [])]
            else:
                own = resolve(package, node.module or "")
                if own is None:
                    continue
                target = own.split(".") if own else []
            found |= {".".join([*target, a.name]) for a in node.names} | {".".join(target)}
        elif isinstance(node, ast.Import):
            found |= {own for a in node.names if (own := resolve(package, a.name)) is not None}
        elif isinstance(node, ast.Call) and ast.unparse(node.func).split(".")[-1] in ("import_module", "__import__"):
            target = dynamic_target(node, package, consts)
            if target is not None:
                found.add(target)
    return found


def test_no_module_imports_from_a_layer_above_its_own():
    known = modules()
    upward = [
        (name, target)
        for name, path in known.items()
        for target in imports(name, path)
        if target in known and layer(target) > layer(name)
    ]
    assert upward == []


def test_no_import_circle_between_modules():
    known = modules()
    graph = {name: {t for t in imports(name, path) if t in known and t != name} for name, path in known.items()}
    state: dict[str, int] = {}

    def visit(node, trail):
        state[node] = 1
        for nxt in graph[node]:
            if state.get(nxt) == 1:
                raise AssertionError(f"import circle: {' -> '.join([*trail, node, nxt])}")
            if nxt not in state:
                visit(nxt, [*trail, node])
        state[node] = 2

    for name in graph:
        if name not in state:
            visit(name, [])


def bpy_free() -> list[str]:
    """The modules docs/architecture.md's table marks bpy-free: a room whose bpy column says "no", or the
    modules its column names before ": no"."""
    known = modules()
    out = []
    for line in (ROOT / "docs" / "architecture.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 4 or not cells[0].isdigit():
            continue
        room = cells[1].strip("`/").replace("/", ".")
        if cells[3] == "no":
            out += [m for m in known if m == room or m.startswith(room + ".")]
        elif cells[3].endswith(": no"):
            out += [f"{room}.{m}" for m in re.findall(r"`(\w+)`", cells[3])]
    assert out, "docs/architecture.md's table names no bpy-free room"
    assert set(out) <= set(known), f"the table names modules that do not exist: {set(out) - set(known)}"
    return sorted(set(out))


def test_the_bpy_free_rooms_hold_no_import_of_bpy():
    known = modules()
    found = [
        name
        for name in bpy_free()
        for node in ast.walk(ast.parse(known[name].read_text()))
        if isinstance(node, ast.Import | ast.ImportFrom)
        and any(
            (a.name if isinstance(node, ast.Import) else node.module or "").split(".")[0] == "bpy" for a in node.names
        )
    ]
    assert found == []


def test_the_bpy_free_rooms_import_no_bpy_when_loaded():
    code = (
        "import sys; sys.path.insert(0, 'samples'); import lab; lab.load(); import importlib\n"
        f"for m in {bpy_free()!r}: importlib.import_module('illumination_lab.' + m)\n"
        "print('bpy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
