"""Node `gravity_hold`: gravity compensation plus damping, the safe fallback."""

from controllers_pkg.controller_node import ControllerNode


class GravityHoldNode(ControllerNode):
    law_name = "gravity_hold"


def main(args=None):
    return GravityHoldNode.main(args)


if __name__ == "__main__":
    raise SystemExit(main())
