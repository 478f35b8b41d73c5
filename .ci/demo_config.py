"""Write the demo campaign CI runs (``vppdic.testing.demo``): the shipped demo scenes, or a
short version of them (the scenes of the given vacuum levels, 7 frames each).

    python .ci/demo_config.py SCENES_DIR CONFIG_YAML [full|short] [VACUA]

VACUA is a comma-separated list of scene-name endings (default ``91kPa``: one test). The
numbers of both installs are compared either way.
"""
import sys

from vppdic.testing.demo import write_demo_campaign


def main(scenes_dir: str, config_yaml: str, mode: str = "short", vacua: str = "91kPa") -> int:
    names = write_demo_campaign(scenes_dir, config_yaml, mode,
                                vacua=tuple(v for v in vacua.split(",") if v))
    print(f"CI demo ({mode}): {', '.join(names)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:5]))
