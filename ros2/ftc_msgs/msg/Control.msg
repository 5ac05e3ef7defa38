# The control u held over [t_k, t_k+1) (ftc's idl/ftc_msgs.idl, Control).
uint32 agent
int64 step
float64[3] u      # m/s^2, per axis (entries from the dimension d on are 0)
int64 stamp_ns
