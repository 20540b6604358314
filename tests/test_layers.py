"""The layers of DESIGN.md, read from the imports of every module of the package."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "armbench"
# Layer -> the armbench subpackages it must not import (DESIGN.md: dynamics <- envs, controllers <- analysis,
# benchmarks <- cli; record is pure I/O).
FORBIDDEN = {
    "dynamics": {"envs", "controllers", "analysis", "benchmarks", "record", "cli"},
    "envs": {"controllers", "analysis", "benchmarks", "record", "cli"},
    "controllers": {"envs", "analysis", "benchmarks", "record", "cli"},
    "record": {"dynamics", "envs", "controllers", "analysis", "benchmarks", "cli", "checks"},
    "analysis": {"benchmarks", "cli"},
    "benchmarks": {"analysis", "cli"},
}


def imported_subpackages(path: Path) -> list[tuple[int, str]]:
    """Returns (line, armbench subpackage) for every import of armbench.<x> in a file, function-local ones too."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            modules = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            modules = [node.module]
            if node.module == "armbench":  # from armbench import envs, ...
                modules += [f"armbench.{alias.name}" for alias in node.names]
        else:
            continue
        for module in modules:
            parts = module.split(".")
            if parts[0] == "armbench" and len(parts) > 1:
                found.append((node.lineno, parts[1]))
    return found


@pytest.mark.parametrize("layer", sorted(FORBIDDEN))
def test_a_layer_imports_no_layer_above_it(layer):
    """No module of the layer imports a subpackage the design puts above it (or beside it, for envs/controllers)."""
    violations = [
        f"{path.relative_to(PACKAGE.parent)}:{line} imports armbench.{target}"
        for path in sorted((PACKAGE / layer).rglob("*.py"))
        for line, target in imported_subpackages(path)
        if target in FORBIDDEN[layer]
    ]
    assert not violations, "\n".join(violations)


def test_the_shared_input_checks_import_nothing_of_armbench():
    """armbench/checks.py sits below every layer (each checks its inputs with it), so it imports no armbench module."""
    assert imported_subpackages(PACKAGE / "checks.py") == []


def test_the_checker_sees_a_forbidden_import(tmp_path):
    """A module that imports armbench.envs from dynamics is caught (the check can fail)."""
    module = tmp_path / "bad.py"
    module.write_text("def f():\n    from armbench.envs.arm_env import ArmEnv\n    import armbench.cli\n")
    assert imported_subpackages(module) == [(2, "envs"), (3, "cli")]
