"""Node `pd`: the paper's linear position control (PD, optional integral) about the setpoint."""

from controllers_pkg.controller_node import ControllerNode


class PdNode(ControllerNode):
    law_name = "pd"


def main(args=None):
    return PdNode.main(args)


if __name__ == "__main__":
    raise SystemExit(main())
