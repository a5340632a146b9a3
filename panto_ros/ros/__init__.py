"""The thin ROS layer shared by the nodes: QoS profiles, message building, parameters.

Everything that knows both rclpy/panto_msgs and the core lives here, so that the nodes
stay shells: ``qos`` (named QoS profiles), ``messages`` (core records <-> messages, SI,
stamps), ``parameters`` (descriptors and validation from the core ranges), ``main`` (the
``main()`` of a one-node executable) and ``convert`` (any message -> plain data for
``panto echo``).
"""
