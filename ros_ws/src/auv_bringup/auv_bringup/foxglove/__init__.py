"""Foxglove WebSocket server for a running graph or a bag, with no ROS install (foxglove_bridge is C++).

The protocol (foxglove.websocket.v1) is served by server.py on `websockets`: foxglove-sdk's server speaks
only the renamed foxglove.sdk.v1 (see server.py's docstring for why that matters).

address.py  HOST:PORT parsing and the loopback rule (pure)
values.py   ROS parameter values <-> the protocol's JSON parameters, parameter names
server.py   the protocol server: channels and messages from the recorder's tap, time from /clock, the client's
            parameter / service / publish requests handed to a GraphAccess
access.py   GraphAccess on DDS (processes, composed engines) and on the batch engine's in-process bus
live.py     what GraphRun calls: start, attach to the recorder and the graph, poll, close
replay.py   serve a bag at a chosen rate (auv bag play --foxglove)
"""
