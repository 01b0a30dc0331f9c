"""The pinned kinematics stack imports together (placo 0.10.2 needs pin 3.8.0 exactly)."""


def test_pinocchio_and_placo_import_together():
    import pinocchio
    import placo

    assert pinocchio.__version__ == "3.8.0"
    assert hasattr(placo, "KinematicsSolver")


def test_package_import_is_light():
    import subprocess
    import sys

    code = (
        "import sys, anthro_stack, anthro_stack.cli, anthro_stack.config;"
        "heavy = [m for m in ('torch', 'pybullet', 'can', 'pinocchio') if m in sys.modules];"
        "print(heavy); assert not heavy"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_importing_the_package_registers_the_env_ids_and_stays_light():
    import subprocess
    import sys

    code = (
        "import sys, gymnasium, anthro_stack;"
        "assert 'AnthroPush-v0' in gymnasium.registry, 'not registered';"
        "assert 'AnthroPickAndPlace-v0' in gymnasium.registry;"
        "heavy = [m for m in ('torch', 'pybullet', 'can', 'pinocchio') if m in sys.modules];"
        "assert not heavy, heavy"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
