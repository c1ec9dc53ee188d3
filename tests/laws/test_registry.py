"""The law registry: the built-in laws are found, a bad law is refused at once, and the kernel
build refuses a name bound to two functions."""

import inspect
import sys
import types

import pytest

from rapidmove.laws import LAWS, ROLES, LawSpec, hill, power, register_law, unregister_law
from rapidmove.model.parameters import ParameterSpec
from rapidmove.solver.build import build, source_files


def _module(name, **extra):
    """A law module made from Hill's functions, with ``extra`` globals on top."""
    module = types.ModuleType(name)
    for role in (*ROLES, "record", "scaled", "reshaped"):
        setattr(module, role, getattr(hill, role))
    module.HILL_C, module.HILL_V0 = hill.HILL_C, hill.HILL_V0
    vars(module).update(extra)
    sys.modules[name] = module
    return module


def test_builtin_laws_are_found_in_order():
    assert list(LAWS) == ["power", "hill", "power-linear"]
    assert LAWS["power"].module is power and LAWS["power"].parameters == ("damping", "exponent")
    with pytest.raises(ValueError, match="rapidmove's own"):
        unregister_law("hill")


def test_a_law_without_a_role_is_refused():
    module = _module("law_without_role")
    del module.w_force
    with pytest.raises(TypeError, match="lacks w_force"):
        LawSpec("broken", "?", "?", module=module)


def test_a_name_or_parameter_taken_is_refused():
    module = _module("law_twice")
    with pytest.raises(ValueError, match="registered already"):
        register_law(LawSpec("hill", "?", "?", module=module))
    clash = LawSpec("other", "?", "?", module=module,
                    new_parameters=(ParameterSpec("hill_force", "N", 1.0),))
    with pytest.raises(ValueError, match="parameter 'hill_force' belongs to law 'hill'"):
        register_law(clash)
    assert "other" not in LAWS


def test_build_refuses_a_global_bound_to_two_functions():
    # a law module whose global ``accel`` is not the kernel's accel would change the kernel's
    # without a word: Hill's law again, its functions defined in a module with that global
    module = types.ModuleType("law_with_clash")
    module.__package__ = "rapidmove.laws"  # for its relative imports
    sys.modules[module.__name__] = module
    exec(compile(inspect.getsource(hill), "law_with_clash.py", "exec"), vars(module))
    module.accel = lambda x, v, c, prm: 0.0
    register_law(LawSpec("clash", "?", "?", module=module))
    try:
        with pytest.raises(RuntimeError, match="accel"):
            build("clash")
    finally:
        unregister_law("clash")


def test_source_files_cover_the_law():
    files = {f.name for f in source_files("power-linear")}
    # the law's module and the power law's, whose helpers it uses
    assert {"power_linear.py", "power.py", "kernel.py", "build.py", "roles.py"} <= files
    assert "hill.py" not in files
