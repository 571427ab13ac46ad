# expect: 4:8: modules.air: missing required key 'type'
fountain: 1
modules:
  air: {exit_height: 1}
