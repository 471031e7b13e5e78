"""``--target-net ONNX``: the benches' option to run another network for the learned target
(a variant written by ``bench/train_target_net.py --out``) instead of the shipped file."""
from __future__ import annotations

import argparse
import os

from fastorient.vision import target_net


def add_target_net_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--target-net ONNX`` to ``parser``."""
    parser.add_argument("--target-net", metavar="ONNX", default=None,
                        help="run this network file for the learned target instead of the "
                             "shipped one")


def use_target_net_option(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Name ``args.target_net`` (if given) in :data:`~fastorient.vision.target_net.NET_ENV`,
    which this process and the workers it starts read (a network this process loaded before is
    dropped); a missing file is a usage error."""
    if not args.target_net:
        return
    if not os.path.isfile(args.target_net):
        parser.error(f"--target-net: no such file: {args.target_net}")
    os.environ[target_net.NET_ENV] = os.path.abspath(args.target_net)
    target_net.default_net.cache_clear()
