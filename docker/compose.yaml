# guk serve with its database in a named volume and an access token from the environment:
#   export GUK_TOKEN=$(openssl rand -hex 16)
#   docker compose -f docker/compose.yaml up --build
# Published on 127.0.0.1 only; set GUK_PUBLISH=0.0.0.0 (and keep the token) to serve a lab
# network, and GUK_ALLOWED_HOSTS to the names people use in their browser.
services:
  guk:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: guk-formation
    environment:
      GUK_TOKEN: ${GUK_TOKEN:?set GUK_TOKEN, e.g. export GUK_TOKEN=$(openssl rand -hex 16)}
      # No value: taken from your environment where set, else left unset (an empty default,
      # `${GUK_ALLOWED_HOSTS:-}`, reaches the container unsubstituted with podman-compose 1.0).
      GUK_ALLOWED_HOSTS:
      GUK_RETAIN_DAYS: ${GUK_RETAIN_DAYS:-0}
    ports:
      - "${GUK_PUBLISH:-127.0.0.1}:${GUK_HOST_PORT:-8080}:8080"
    volumes:
      - guk-data:/data
    restart: unless-stopped
volumes:
  guk-data:
