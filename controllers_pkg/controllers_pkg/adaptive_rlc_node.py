"""Node `adaptive_rlc`: PD plus repetitive learning whose delay follows the measured wave period."""

from controllers_pkg.controller_node import ControllerNode


class AdaptiveRlcNode(ControllerNode):
    law_name = "adaptive_rlc"


def main(args=None):
    return AdaptiveRlcNode.main(args)


if __name__ == "__main__":
    raise SystemExit(main())
