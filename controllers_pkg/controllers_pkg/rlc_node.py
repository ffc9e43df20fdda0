"""Node `rlc`: PD plus the paper's repetitive learning controller with a fixed delay (Fig. 5)."""

from controllers_pkg.controller_node import ControllerNode


class RlcNode(ControllerNode):
    law_name = "rlc"


def main(args=None):
    return RlcNode.main(args)


if __name__ == "__main__":
    raise SystemExit(main())
