"""How ``examples/px4_attitude.ulg`` was made: the ``vehicle_attitude`` topic of a real PX4 flight
log (pyulog's ``test/sample_log_small.ulg``: PX4 on a CubeOrange, 1,298 attitude samples over 26 s),
written again by pyulog with that topic only (124 KB instead of 922 KB). Run:
``python examples/make_px4_attitude.py path/to/sample_log_small.ulg`` (needs ``eulerlab[ulog]``).

The log is PX4's, under its BSD 3-clause licence (https://github.com/PX4/pyulog, LICENSE.md):

    Copyright (c) 2016, PX4 Pro Drone Autopilot. All rights reserved.
    Redistribution and use in source and binary forms, with or without modification, are permitted
    provided that the following conditions are met: redistributions of source code must retain the
    above copyright notice, this list of conditions and the following disclaimer; redistributions in
    binary form must reproduce the above copyright notice, this list of conditions and the following
    disclaimer in the documentation and/or other materials provided with the distribution; neither
    the name of PX4 nor the names of its contributors may be used to endorse or promote products
    derived from this software without specific prior written permission. THIS SOFTWARE IS PROVIDED
    BY THE COPYRIGHT HOLDERS AND CONTRIBUTORS "AS IS" AND ANY EXPRESS OR IMPLIED WARRANTIES ARE
    DISCLAIMED.
"""

import sys
from pathlib import Path

from pyulog import ULog

if __name__ == "__main__":
    source = Path(sys.argv[1])
    ULog(str(source), ["vehicle_attitude"]).write_ulog(str(Path(__file__).with_name("px4_attitude.ulg")))
