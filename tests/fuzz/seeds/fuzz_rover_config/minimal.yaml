config_version: 1
can:
  interface: vcan0
camera:
  source: image_dir
  image_dir: /tmp/x
