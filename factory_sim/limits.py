"""The largest runs the simulator accepts: beyond these a run is almost surely a typo."""

MAX_AGVS = 200          # beyond this a run takes minutes and no shipped floor has room
MAX_HOURS = 168.0       # a week of shifts
HIL_MAX_TIMEOUTS = 3    # waits in a row for one firmware reply: a dead link would cost a wait a
                        # step, hours a round; a live one, even garbled, answers within one
HIL_MAX_RESENDS = 32    # inputs sent again within one wait on bad replies: a babbling firmware
                        # gets no more; 1 % garbled bytes spoil a reply in 6, 32 in a row never
