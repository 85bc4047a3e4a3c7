services:
  guk:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "8080:8080"
    volumes:
      - guk-data:/data
volumes:
  guk-data:
