name: rover
wheel_diameter 0.2
axles: []
