# Everything on this machine, DDS over multicast on one interface (use plain `ftc run` for
# loopback-only runs, which is the default and needs no inventory).
dds: {domain: 7, discovery: multicast}
orchestrator: {address: 127.0.0.1}
hosts:
  local: {address: 127.0.0.1, launcher: local}
placement: {default: local}
