"""Write the demo campaign CI runs (``vppdic.testing.demo``): the shipped demo scenes, or a
short version of them.

    python .ci/demo_config.py SCENES_DIR CONFIG_YAML [full|short]

The numbers of both installs are compared either way.
"""
import sys

from vppdic.testing.demo import write_demo_campaign


def main(scenes_dir: str, config_yaml: str, mode: str = "short") -> int:
    names = write_demo_campaign(scenes_dir, config_yaml, mode)
    print(f"CI demo ({mode}): {', '.join(names)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
