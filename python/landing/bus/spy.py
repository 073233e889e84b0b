"""Watch the LCM traffic live in lcm-spy, with the project's message types decoded.

Runs the lcm wheel's own lcm-spy launcher (which puts the wheel's lcm.jar and
chart jars on the class path) with build/landing_msgs.jar added through
CLASSPATH. lcm-spy is a Java GUI: it needs java and an X display.
"""
import os
import shutil
import sys
from pathlib import Path

import lcm

from landing.paths import lcm_types_jar

LCM_DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"
NO_DISPLAY_HELP = """\
landing spy: $DISPLAY is not set; lcm-spy needs an X display. Without a screen, use Xvfb:
    xvfb-run landing spy
or
    Xvfb :99 & DISPLAY=:99 landing spy"""


def add_arguments(parser) -> None:
    parser.add_argument(
        "--lcm-url",
        default=os.environ.get("LCM_DEFAULT_URL", LCM_DEFAULT_URL),
        help="LCM provider URL (default: $LCM_DEFAULT_URL, else %(default)s)",
    )


def wheel_spy_launcher() -> Path:
    """The lcm wheel's shell script `bin/lcm-spy` (not the Python console wrapper)."""
    return Path(lcm.__file__).resolve().parent.parent / "bin" / "lcm-spy"


def main(args) -> int:
    if not os.environ.get("DISPLAY"):
        print(NO_DISPLAY_HELP, file=sys.stderr)
        return 1
    if shutil.which("java") is None:
        print("landing spy: java not found; run scripts/setup-system.sh (installs a JDK)", file=sys.stderr)
        return 1
    launcher = wheel_spy_launcher()
    if not launcher.is_file():
        print(f"landing spy: {launcher} is missing; is the lcm wheel installed?", file=sys.stderr)
        return 1
    jar = lcm_types_jar()
    if not jar.is_file():
        print(f"landing spy: {jar} not found (run `make build`); messages will not be decoded", file=sys.stderr)
    env = dict(os.environ)
    env["CLASSPATH"] = os.pathsep.join(p for p in (str(jar), env.get("CLASSPATH")) if p)
    # exec: signals and the exit status go straight to the JVM, no orphan is left behind.
    os.execve(launcher, [str(launcher), "--lcm-url", args.lcm_url], env)


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(prog="landing spy", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(parser)
    sys.exit(main(parser.parse_args()))
