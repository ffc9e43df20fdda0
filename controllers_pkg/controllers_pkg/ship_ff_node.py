"""Node `ship_ff`: computed torque with the measured deck motion fed forward (Eq. 21), PD on the rest."""

from controllers_pkg.controller_node import ControllerNode


class ShipFfNode(ControllerNode):
    law_name = "ship_ff"


def main(args=None):
    return ShipFfNode.main(args)


if __name__ == "__main__":
    raise SystemExit(main())
