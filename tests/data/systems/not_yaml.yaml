schema: mil.system/1
name: broken
fmus: {plant: {fmu: plant}
connections: [
