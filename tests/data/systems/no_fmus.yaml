schema: mil.system/1
name: broken
connections: []
