name: [rover
