# docker compose up -d, then create the first admin token:
#   docker compose run --rm rotometer token create --admin
services:
  rotometer:
    build: .
    image: rotometer:latest
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - rotometer-data:/data
    environment:
      ROTOMETER_BIND: 0.0.0.0:8080
      ROTOMETER_DATA_DIR: /data
      # ROTOMETER_WORKERS: "2"
      # ROTOMETER_MAX_UPLOAD_BYTES: "2147483648"
    # Running jobs get ROTOMETER_SHUTDOWN_GRACE_S (20 s) to finish on stop.
    stop_grace_period: 30s
    healthcheck:
      # The image has no curl, and CMD-SHELL runs dash (no /dev/tcp): the binary checks itself.
      test: ["CMD", "rotometer", "healthcheck"]
      interval: 30s
      timeout: 5s
      retries: 3
    restart: unless-stopped
volumes:
  rotometer-data:
