"""What a system is: blocks, connections, their validation and the calling order."""
from systems.model.connection import Connection
from systems.model.scheduling import order
from systems.model.system import Block, Port, System
from systems.model.validation import SystemError_, validate

__all__ = ["Block", "Connection", "Port", "System", "SystemError_", "order", "validate"]
