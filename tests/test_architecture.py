"""The package's shape: no import cycles (imports inside functions included), a short top
level, and a docstring in every subpackage's ``__init__``."""

from __future__ import annotations

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "src" / "bendmap"
MAX_TOP_LEVEL = 12


def _modules() -> dict[str, Path]:
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        parts = list(p.relative_to(PKG.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = p
    return out


def _imports(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """bendmap modules that ``name`` imports anywhere (module level, functions, TYPE_CHECKING)."""
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name in modules}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            for a in node.names:
                if f"{mod}.{a.name}" in modules:
                    out.add(f"{mod}.{a.name}")
                elif mod in modules:
                    out.add(mod)
    return out - {name}


def import_graph() -> dict[str, set[str]]:
    """Module -> the bendmap modules it imports."""
    modules = _modules()
    return {name: _imports(name, path, modules) for name, path in modules.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle ``[a, b, ..., a]``, or None (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(u: str) -> list[str] | None:
        state[u] = 1
        stack.append(u)
        for v in sorted(graph.get(u, ())):
            if state.get(v) == 1:
                return stack[stack.index(v):] + [v]
            if v not in state and (cycle := visit(v)):
                return cycle
        stack.pop()
        state[u] = 2
        return None

    for m in sorted(graph):
        if m not in state and (cycle := visit(m)):
            return cycle
    return None


def test_no_import_cycles():
    graph = import_graph()
    assert "bendmap.twin.robot" in graph["bendmap.pipeline"]  # imported inside a function
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_the_cycle_finder_finds_function_level_cycles():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None
    source = "def f():\n    from bendmap.report import document\n"
    tree_imports = [n for n in ast.walk(ast.parse(source)) if isinstance(n, ast.ImportFrom)]
    assert tree_imports and tree_imports[0].module == "bendmap.report"  # ast.walk enters defs


def test_top_level_stays_small():
    top = sorted(p.stem for p in PKG.glob("*.py") if p.stem not in ("__init__", "__main__"))
    assert len(top) <= MAX_TOP_LEVEL, f"{len(top)} top-level modules: {', '.join(top)}"


def test_every_subpackage_says_what_lives_there():
    inits = sorted(p for p in PKG.rglob("__init__.py") if p.parent != PKG)
    assert len(inits) >= 10
    for p in inits:
        doc = ast.get_docstring(ast.parse(p.read_text(encoding="utf-8")))
        assert doc and doc.strip(), f"{p.relative_to(PKG.parent)} has no docstring"


def _bendmap_imports(path):
    for n in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(n, ast.ImportFrom) and n.module and n.module.split(".")[0] == "bendmap":
            for a in n.names:
                yield n.lineno, n.module, a.name


def test_scripts_and_benchmarks_import_names_that_exist():
    """The scripts and benchmarks are not run by the tests: a moved name must not break them."""
    import importlib

    root = PKG.parent.parent
    files = sorted([*root.joinpath("scripts").glob("*.py"), *root.joinpath("benchmarks").glob("*.py")])
    assert len(files) >= 5
    missing = []
    for path in files:
        for line, module, name in _bendmap_imports(path):
            mod = importlib.import_module(module)
            if hasattr(mod, name):
                continue
            try:
                importlib.import_module(f"{module}.{name}")
            except ImportError:
                missing.append(f"{path.name}:{line}: {module}.{name}")
    assert not missing, "imports of names that do not exist: " + ", ".join(missing)


def test_benchmarks_move_the_twin_in_the_verifiers_increments():
    """No benchmark moves the multi-section twin or verifies a plan at a hard-coded increment
    (two did, at 10 g): ``step_g`` is a name (``VERIFY_STEP_G``, ``--step-g``), not a number."""
    root = PKG.parent.parent / "benchmarks"
    literal = []
    for path in sorted(root.glob("*.py")):
        for n in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not (isinstance(n, ast.Call) and getattr(n.func, "id", getattr(n.func, "attr", ""))
                    in ("move_sections", "verify_sections_plan")):
                continue
            literal += [f"{path.name}:{n.lineno}" for k in n.keywords
                        if k.arg == "step_g" and isinstance(k.value, ast.Constant)]
    assert not literal, "hard-coded step_g: " + ", ".join(literal)


def test_plan_verifying_benchmarks_take_the_verifiers_increments():
    """They share ``_bench.add_verification_args``: --step-g and --refine-g, defaults the
    verifier's own."""
    import argparse
    import sys

    root = PKG.parent.parent / "benchmarks"
    for name in ("bench_plan_sections.py", "section_plan_joints.py",
                 "section_plan_diagnosis.py"):
        text = (root / name).read_text(encoding="utf-8")
        assert "add_verification_args(ap)" in text, name
    sys.path.insert(0, str(root))
    try:
        from _bench import add_verification_args

        from bendmap.planning.sections_verify import VERIFY_REFINE_G, VERIFY_STEP_G
    finally:
        sys.path.remove(str(root))
    ap = argparse.ArgumentParser()
    add_verification_args(ap)
    args = ap.parse_args([])
    assert (args.step_g, args.refine_g) == (VERIFY_STEP_G, VERIFY_REFINE_G)
    args = ap.parse_args(["--step-g", "2", "--refine-g", "0.125"])
    assert (args.step_g, args.refine_g) == (2.0, 0.125)
    assert ap.parse_args(["--refine-g", "off"]).refine_g is None
