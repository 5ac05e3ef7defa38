# The leader state at t_k (ftc's idl/ftc_msgs.idl, LeaderState).
int64 step        # period k
float64[3] x      # x0(t_k), m, per axis (entries from the dimension d on are 0)
float64[3] v      # v0(t_k), m/s, per axis
int64 stamp_ns    # sender wall clock, ns
