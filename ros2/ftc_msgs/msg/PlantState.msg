# The plant state of one agent at t_k, agent 0 = the leader (ftc's idl/ftc_msgs.idl, PlantState).
uint32 agent
int64 step
float64[3] x      # m, per axis (entries from the dimension d on are 0)
float64[3] v      # m/s, per axis
int64 stamp_ns
