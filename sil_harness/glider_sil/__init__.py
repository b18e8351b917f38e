"""gliderguide SIL harness: the plant, sensors, actuators, buses and lockstep runner."""
